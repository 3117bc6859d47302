"""A mesh part in the viewer: its display mesh and vertex values, the session log, its DFT map."""

import numpy as np
import pytest

from tests.compare.conftest import STANDOFF_MM, raster_recording
from tests.paint.meshes import merge, rectangle, sheet
from tests.viewer.conftest import TARGET_UM, timed_values
from tests.viewer.test_png import read_png_rgb
from twin.exceptions import InvalidInputError
from twin.paint import deposit_recording, load_brush_table, mesh_workpiece
from twin.viewer import (
    PART,
    SessionLog,
    dft_colors,
    log_recording,
    render_dft_figure,
    write_dft_png,
)
from twin.viewer.colormap import BACK_FACE_RGB, NOT_PAINTED_RGB
from twin.viewer.dft_map import DPI
from twin.viewer.mesh_part_display import mesh_part_display
from twin.viewer.mesh_views import mesh_views, painting_normal
from twin.viewer.png import encode_figure_png
from twin.viewer.rrd import read_rrd_summary

SLOPE_UM_PER_MM = 0.03


def panel_mesh(n1, n2, length_mm=1000.0, width_mm=700.0):
    """The flat panel (x 0..1000, y 0..700, z = 0, facing +z) as n1 x n2 grid squares."""
    return rectangle((0.0, 0.0, 0.0), (length_mm, 0.0, 0.0), (0.0, width_mm, 0.0), n1, n2)


def cube_mesh(size_mm=200.0):
    """A closed cube (corner at the origin), normals outward."""
    v = size_mm * np.array(
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
        float,
    )
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (3, 0, 4, 7)]
    faces = [(a, b, c) for a, b, c, _ in quads] + [(a, c, d) for a, _, c, d in quads]
    return v, np.array(faces)


@pytest.fixture(scope="module")
def meshed_panel():
    return mesh_workpiece("meshed_panel", *panel_mesh(20, 14))


def ramp(workpiece):
    return SLOPE_UM_PER_MM * workpiece.centres_mm[:, 0]


@pytest.mark.parametrize(
    ("grid", "max_vertices", "decimated"),
    [((20, 14), 50_000, False), ((1, 1), 50_000, False), ((300, 210), 20_000, True)],
    ids=["faces-refined", "two-triangles", "decimated"],
)
def test_vertex_values_of_a_ramp_are_the_ramp_at_the_vertices(grid, max_vertices, decimated):
    workpiece = mesh_workpiece("meshed_panel", *panel_mesh(*grid))
    display = mesh_part_display(workpiece, 10.0, max_vertices)
    assert display.decimated == decimated
    assert display.vertices_mm.shape[0] <= max_vertices
    values = display.vertex_values(ramp(workpiece))
    expected = SLOPE_UM_PER_MM * display.vertices_mm[:, 0]
    assert np.abs(values - expected).max() <= SLOPE_UM_PER_MM * workpiece.mesh.cell_mm
    # the display covers the part, every triangle facing +z (counter-clockwise from above)
    v, tri = display.vertices_mm, display.triangles
    cross = np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]])
    assert np.all(cross[:, 2] > 0)
    assert 0.5 * cross[:, 2].sum() == pytest.approx(700_000.0, rel=2e-2 if decimated else 1e-9)
    assert np.allclose(display.normals, [0.0, 0.0, 1.0])
    element_ramp = display.triangle_values(ramp(workpiece))
    centroids = v[tri].mean(axis=1)[:, 0]
    assert np.abs(element_ramp - SLOPE_UM_PER_MM * centroids).max() <= (
        SLOPE_UM_PER_MM * (workpiece.mesh.cell_mm if not decimated else 20.0)
    )


def test_refined_faces_share_their_edge_points():
    square = mesh_workpiece("square", *panel_mesh(1, 1, 100.0, 100.0))  # two triangles
    display = mesh_part_display(square, 12.0)
    m = 12  # ceil(diagonal 141.4 / 12) (cells: 29 splits)
    assert display.vertices_mm.shape[0] == (m + 1) ** 2  # one vertex per lattice point
    assert display.triangles.shape[0] == 2 * m * m
    grid = np.rint(display.vertices_mm[:, :2] * m / 100.0)
    assert np.allclose(display.vertices_mm[:, :2], grid * 100.0 / m)
    assert np.unique(grid, axis=0).shape[0] == (m + 1) ** 2


def test_every_display_triangle_holds_cells_and_a_split_as_fine_as_the_cells_is_the_cells():
    cube = mesh_workpiece("cube", *cube_mesh())  # faces split k = 57 ways into cells
    film = np.random.default_rng(3).uniform(0.0, 40.0, cube.cell_count)
    for display_mm in (7.0, 10.0, 40.0):  # m between k / 2 and k, below k / 2, one cell block
        display = mesh_part_display(cube, display_mm)
        assert np.isfinite(display.triangle_values(film)).all(), display_mm
    cells = mesh_part_display(cube, 4.0)  # 4 mm asks for more splits than the cells have
    assert cells.triangles.shape[0] == cube.cell_count
    assert np.array_equal(np.sort(cells.cell_element), np.arange(cube.cell_count))
    assert np.allclose(cells.element_values(film)[cells.cell_element], film, rtol=1e-12, atol=0)


def test_refinement_stays_within_the_vertex_budget():
    workpiece = mesh_workpiece("meshed_panel", *panel_mesh(2, 2))
    display = mesh_part_display(workpiece, 1.0, 5_000)  # 1 mm would give ~700,000 vertices
    assert not display.decimated
    assert 1_000 < display.vertices_mm.shape[0] <= 5_000


def test_masked_faces_show_grey_and_stay_out_of_painted_vertices():
    vertices, faces = panel_mesh(20, 14)
    centroid_x = vertices[faces].mean(axis=1)[:, 0]
    painted = centroid_x < 500.0
    workpiece = mesh_workpiece("half", vertices, faces, painted_faces=painted)
    display = mesh_part_display(workpiece, 10.0)
    film = np.where(workpiece.paint_mask, 10.0, 50.0)
    values = display.vertex_values(film)
    x = display.vertices_mm[:, 0]
    assert np.array_equal(display.painted, x <= 500.0 + 1e-9)
    assert np.allclose(values[display.painted], 10.0)  # the edge at x = 500 too
    assert np.allclose(values[~display.painted], 50.0)


def test_bad_display_arguments_are_refused(meshed_panel):
    from twin.paint import load_workpiece

    with pytest.raises(InvalidInputError, match="not a mesh part"):
        mesh_part_display(load_workpiece("flat_panel", cell_mm=20.0), 10.0)
    with pytest.raises(InvalidInputError, match="display_cell_mm"):
        mesh_part_display(meshed_panel, 0.0)
    with pytest.raises(InvalidInputError, match="one value per cell"):
        mesh_part_display(meshed_panel, 10.0).vertex_values(np.zeros(3))


# ----------------------------------------------------------------------------- session log
def rgba_u32(rgb):
    """Opaque colours (..., 3) uint8 as rerun stores them: one 0xRRGGBBAA number each."""
    channels = np.asarray(rgb).astype(np.uint64)
    return (channels[..., 0] << 24) | (channels[..., 1] << 16) | (channels[..., 2] << 8) | 255


def test_log_dft_colours_the_mesh_vertices_at_each_time(tmp_path, meshed_panel):
    path = tmp_path / "mesh.rrd"
    films = [ramp(meshed_panel) * k for k in (0.5, 1.0, 1.5)]
    with SessionLog(path) as log:
        from twin.pose import Pose

        display = log.log_workpiece(meshed_panel, Pose((1200.0, 500.0, 300.0)), TARGET_UM)
        for k, film in enumerate(films, start=1):
            log.log_dft(float(k), film)
    t, colors = timed_values(path, "/" + PART, "Mesh3D:vertex_colors")
    assert t.tolist() == [0.0, 1.0, 2.0, 3.0]
    assert colors.shape == (4, display.vertices_mm.shape[0])  # packed RGBA, one per vertex
    expected = [np.zeros(meshed_panel.cell_count), *films]
    for row, film in zip(colors, expected, strict=True):
        rgb = dft_colors(display.vertex_values(film), TARGET_UM)
        packed = rgba_u32(rgb)
        assert np.array_equal(row.astype(np.uint64), packed)


def test_a_mesh_replay_logs_the_mesh_with_vertex_colours_at_the_keyframes(tmp_path):
    path = tmp_path / "replay.rrd"
    recording = raster_recording(rows=2)
    workpiece = mesh_workpiece("flat_panel", *panel_mesh(20, 14))  # its booth and spec
    with SessionLog(path) as log:
        result = log_recording(log, recording, workpiece, target_um=TARGET_UM)
    part = read_rrd_summary(path).entities["/" + PART]
    assert {"Mesh3D:vertex_positions", "Mesh3D:triangle_indices"} <= part.static
    assert "Mesh3D:vertex_normals" in part.static
    assert "Mesh3D:vertex_colors" in part.timed and "Mesh3D:vertex_colors" not in part.static
    assert result.keyframes >= 3
    assert part.timed_rows == result.keyframes + 1
    _, colors = timed_values(path, "/" + PART, "Mesh3D:vertex_colors")
    assert colors.shape[0] == result.keyframes + 1
    bare = rgba_u32(dft_colors(0.0, TARGET_UM))
    coloured = np.count_nonzero(colors.astype(np.uint64) != bare, axis=1)
    assert coloured[0] == 0 and coloured[-1] > 0.05 * colors.shape[1]
    assert np.all(np.diff(coloured) >= 0) and len(set(coloured.tolist())) >= 3  # paint builds up
    reference = deposit_recording(recording, workpiece, load_brush_table()).score(TARGET_UM)
    assert result.score.dft_mean_um == pytest.approx(reference.dft_mean_um, rel=1e-2)
    _, standoff = timed_values(path, "/plots/standoff_mm", "Scalars:scalars")
    assert np.allclose(standoff, STANDOFF_MM, atol=1e-3)  # ray cast onto the mesh


# ------------------------------------------------------------------------------- DFT map
STRIPE_UM = 31.0  # inside one colour step (a step edge would show float rounding)


def stripe(workpiece, x0_mm=300.0, x1_mm=500.0):
    x = workpiece.centres_mm[:, 0]
    return np.where((x >= x0_mm) & (x <= x1_mm), STRIPE_UM, 0.0)


@pytest.fixture(scope="module")
def stripe_picture(meshed_panel):
    figure = render_dft_figure(meshed_panel, stripe(meshed_panel), TARGET_UM, subtitle="s")
    return figure, read_png_rgb(encode_figure_png(figure))


def pixel(image, axes, xy):
    col, row_up = axes.transData.transform(xy)
    return image[image.shape[0] - 1 - int(row_up), int(col)].tolist()


def test_the_map_of_a_mesh_part_is_a_png_of_the_figure_size(tmp_path, meshed_panel):
    path = write_dft_png(tmp_path / "dft.png", meshed_panel, stripe(meshed_panel), TARGET_UM)
    image = read_png_rgb(path.read_bytes())
    figure = render_dft_figure(meshed_panel, stripe(meshed_panel), TARGET_UM)
    width, height = figure.get_size_inches() * DPI
    assert image.shape == (round(height), round(width), 3)
    assert image.shape[1] > 900 and image.shape[0] > 400
    again = write_dft_png(tmp_path / "again.png", meshed_panel, stripe(meshed_panel), TARGET_UM)
    assert again.read_bytes() == path.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.png", "dft.png"]


def test_the_map_has_the_title_line_and_colour_bar_of_the_flat_maps(stripe_picture):
    figure, _ = stripe_picture
    *views, bar = figure.axes
    assert [t.get_text() for t in figure.texts] == [
        "meshed_panel: dry film thickness, target 30 µm",
        "s",
    ]
    assert [a.get_title() for a in views] == ["front: from +z", "oblique: from (0.50, 0.50, 0.71)"]
    assert (views[0].get_xlabel(), views[0].get_ylabel()) == ("x [mm]", "y [mm]")
    assert [t.get_text() for t in bar.get_yticklabels()] == [
        "0", "15", "24", "27", "30", "33", "36", "45"
    ]  # fmt: skip
    assert "target ±10 %" in [t.get_text() for t in bar.texts]


def test_a_painted_stripe_shows_where_it_was_painted_in_every_view(stripe_picture, meshed_panel):
    figure, image = stripe_picture
    painted, bare = dft_colors([STRIPE_UM, 0.0], TARGET_UM).tolist()
    for axes, view in zip(figure.axes[:2], mesh_views(meshed_panel), strict=True):
        for y in (100.0, 350.0, 600.0):
            for x, expected in ((400.0, painted), (150.0, bare), (800.0, bare)):
                assert pixel(image, axes, view.project([x, y, 0.0])) == expected, (view.title, x)


def test_a_stroke_painted_by_the_deposition_shows_under_its_path_in_every_view(meshed_panel):
    recording = raster_recording(rows=1)  # one stroke along x 300..700 mm at y = 250 mm
    film = deposit_recording(recording, meshed_panel, load_brush_table()).dft_um
    figure = render_dft_figure(meshed_panel, film, TARGET_UM)
    image = read_png_rgb(encode_figure_png(figure))
    centres = meshed_panel.centres_mm
    bare = dft_colors(0.0, TARGET_UM).tolist()
    for axes, view in zip(figure.axes[:2], mesh_views(meshed_panel), strict=True):
        for x in (400.0, 500.0, 600.0):  # under the stroke: the film there, within 10 %
            near = film[np.argmin(np.hypot(centres[:, 0] - x, centres[:, 1] - 250.0))]
            assert near > 0.5 * TARGET_UM
            shades = dft_colors(np.linspace(0.9, 1.1, 81) * near, TARGET_UM).tolist()
            assert pixel(image, axes, view.project([x, 250.0, 0.0])) in shades, (view.title, x)
        for x, y in ((500.0, 600.0), (80.0, 250.0), (920.0, 250.0)):  # far from it: bare
            assert pixel(image, axes, view.project([x, y, 0.0])) == bare, (view.title, x, y)


def test_faces_not_to_be_painted_are_grey():
    vertices, faces = panel_mesh(10, 7)
    centroid_x = vertices[faces].mean(axis=1)[:, 0]
    workpiece = mesh_workpiece("masked", vertices, faces, painted_faces=centroid_x < 700.0)
    figure = render_dft_figure(workpiece, np.full(workpiece.cell_count, STRIPE_UM), TARGET_UM)
    image = read_png_rgb(encode_figure_png(figure))
    front = mesh_views(workpiece)[0]
    assert pixel(image, figure.axes[0], front.project([850.0, 350.0, 0.0])) == list(NOT_PAINTED_RGB)
    assert pixel(image, figure.axes[0], front.project([350.0, 350.0, 0.0])) == (
        dft_colors(STRIPE_UM, TARGET_UM).tolist()
    )


def test_the_views_follow_the_painting_normal_and_show_the_backs_of_faces_dark():
    vertices, faces = panel_mesh(10, 7)
    assert painting_normal(mesh_workpiece("flat", vertices, faces)).tolist() == [0.0, 0.0, 1.0]
    flipped = mesh_workpiece("flipped", vertices, faces[:, ::-1])
    assert painting_normal(flipped).tolist() == [0.0, 0.0, -1.0]
    for tilt_deg, along_z in ((4.0, True), (6.0, False)):  # snapped to the axis within 5 deg
        c, s = np.cos(np.radians(tilt_deg)), np.sin(np.radians(tilt_deg))
        tilted = mesh_workpiece(
            "tilted", vertices @ np.array([[1, 0, 0], [0, c, s], [0, -s, c]]), faces
        )
        assert (painting_normal(tilted).tolist() == [0.0, 0.0, 1.0]) == along_z, tilt_deg
    cube = mesh_workpiece("cube", *cube_mesh())
    assert painting_normal(cube).tolist() == [1.0, 0.0, 0.0]  # normals cancel: the first axis
    # a floor with a wall at x = 1000 facing it (-x): the oblique view, from +x, sees its back
    z, y = np.meshgrid(np.linspace(0.0, 200.0, 3), np.linspace(0.0, 700.0, 8), indexing="ij")
    wall = sheet(np.stack((np.full_like(z, 1000.0), y, z), axis=-1))
    bracket = mesh_workpiece("bracket", *merge((vertices, faces), wall))
    front, oblique = mesh_views(bracket)
    assert front.toward[0] < 0 < front.toward[2] and oblique.toward[0] > 0
    film = np.full(bracket.cell_count, STRIPE_UM)
    figure = render_dft_figure(bracket, film, TARGET_UM)
    image = read_png_rgb(encode_figure_png(figure))
    assert pixel(image, figure.axes[1], oblique.project([1000.0, 350.0, 100.0])) == list(
        BACK_FACE_RGB
    )
    film_rgb = dft_colors(STRIPE_UM, TARGET_UM).tolist()
    assert pixel(image, figure.axes[1], oblique.project([500.0, 350.0, 0.0])) == film_rgb
    # a closed part: every face seen in either view is a front one
    figure = render_dft_figure(cube, np.full(cube.cell_count, STRIPE_UM), TARGET_UM)
    image = read_png_rgb(encode_figure_png(figure))
    for axes, view in zip(figure.axes[:2], mesh_views(cube), strict=True):
        centre = view.project([100.0, 100.0, 100.0])
        assert pixel(image, axes, centre) == film_rgb, view.title


def test_bad_films_of_a_mesh_part_are_refused_and_nothing_is_written(tmp_path, meshed_panel):
    out = tmp_path / "dft.png"
    for film, target, message in (
        (np.zeros(5), TARGET_UM, "one value per cell"),
        (np.full(meshed_panel.cell_count, np.nan), TARGET_UM, "finite"),
        (np.zeros(meshed_panel.cell_count), 0.0, "target_um"),
    ):
        with pytest.raises(InvalidInputError, match=message):
            write_dft_png(out, meshed_panel, film, target)
    assert not list(tmp_path.iterdir())
