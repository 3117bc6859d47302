"""A virtual IRC5 with Robot Web Services: controller and RWS server, started and stopped together.

A PC application meets it as it meets a real IRC5 (docs/architecture.md §7).
``twin teach online --controller twin://``, ``twin controller --rws``, the online rehearsals,
the benchmarks and the tests all set up their virtual IRC5 here.
"""

import tempfile
from pathlib import Path
from types import TracebackType

from twin.controller.config import ControllerConfig
from twin.controller.controller import VirtualController
from twin.controller.rws.controller_backend import ControllerBackend
from twin.controller.rws.digest import DigestCredentials
from twin.controller.rws.server import RwsConfig, RwsServer
from twin.part import PartDefinition

LOOPBACK = "127.0.0.1"


class VirtualIrc5:
    """A :class:`VirtualController` with its :class:`RwsServer` on one file root.

    Built stopped (the controller loaded, the RWS port bound); :meth:`start` (or ``with``)
    serves RWS and starts the RAPID program, :meth:`close` stops both. The caller ticks the
    controller (lockstep) or starts its real-time loop (``controller.serve()``).
    """

    def __init__(
        self,
        config: ControllerConfig | None = None,
        program: str | None = None,
        part: "str | PartDefinition | None" = None,
        sensor_address: tuple[str, int] | None = None,
        *,
        rws_host: str = LOOPBACK,
        rws_port: int = 0,
        rws_credentials: DigestCredentials | None = None,
        file_root: Path | None = None,
        start_program: bool = True,
    ) -> None:
        """Build the controller and bind its RWS server.

        Args:
            config: the controller configuration (thesis profile by default).
            program: ``online-teaching``, ``egm-joint``, ``egm-pose``, a ``.mod`` path, or None
                (no program: load one over RWS).
            part: the part to paint (a built-in name, a part folder, a mesh file, or its
                definition) or None for no paint.
            sensor_address: where the EGM sensor listens (None = no EGM link).
            rws_host: address RWS binds.
            rws_port: RWS TCP port; 0 picks a free one (see :attr:`base_url`).
            rws_credentials: the RWS user and password (None: RobotWare's defaults, which
                only a loopback ``rws_host`` accepts).
            file_root: folder of the RWS file service (created if missing); None = a temporary
                folder, removed on :meth:`close`.
            start_program: :meth:`start` starts the loaded program from its program pointer;
                False leaves that to the caller or to an RWS client.

        Raises:
            RapidProgramError: the program cannot be loaded (file:line).
            RapidError: the program does not parse (file:line:col).
            RwsExposedError: ``rws_host`` is not loopback and the password is the default.
            OSError: the EGM socket or the RWS address cannot be opened, or the file root
                cannot be created.

        """
        self._temporary = (
            tempfile.TemporaryDirectory(prefix="twin-rws-") if file_root is None else None
        )
        root = Path(self._temporary.name) if self._temporary is not None else Path(file_root)
        self._start_program = start_program and program is not None
        self._closed = False
        try:
            self.controller = VirtualController(
                config, program=program, sensor_address=sensor_address, part=part
            )
        except BaseException:
            self._remove_temporary()
            raise
        try:
            self.server = RwsServer(
                ControllerBackend(self.controller),
                RwsConfig(
                    file_root=root,
                    host=rws_host,
                    port=rws_port,
                    credentials=rws_credentials or DigestCredentials(),
                ),
            )
        except BaseException:
            self.controller.shutdown()
            self._remove_temporary()
            raise

    @property
    def base_url(self) -> str:
        """``http://host:port`` of the RWS server."""
        return self.server.base_url

    @property
    def file_root(self) -> Path:
        """The folder the RWS file service serves."""
        return self.server.file_root

    def start(self) -> "VirtualIrc5":
        """Serve RWS, then start the program (unless built with ``start_program=False``).

        Raises:
            ControllerStateError: the motors are off.

        """
        self.server.start()
        if self._start_program:
            self.controller.start()
        return self

    def close(self) -> None:
        """Stop RWS and shut the controller down; a second call does nothing.

        The controller's state stays readable; a temporary file root is removed.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self.server.stop()
        finally:
            self.controller.shutdown()
            self._remove_temporary()

    def _remove_temporary(self) -> None:
        if self._temporary is not None:
            self._temporary.cleanup()

    def __enter__(self) -> "VirtualIrc5":
        try:
            return self.start()
        except BaseException:
            self.close()
            raise

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
