"""Parts to paint: the built-in parts as meshes and the automatic raster of any part."""

__all__: list[str] = []
