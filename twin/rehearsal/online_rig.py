"""A virtual controller running the Online Teaching program, for an online rehearsal.

The controller (``twin.controller``, lockstep or real time) serves RWS on loopback; the
teaching session reaches it the way it reaches a real IRC5, through ``egm_bridge`` only: an EGM
:class:`~egm_bridge.SensorEndpoint` and an :class:`~egm_bridge.RwsClient`. With ``faults``, an
:class:`~egm_bridge.FaultProxy` sits on the EGM link (the controller sends to the proxy, the
proxy forwards to the sensor and back), seeded, dropping and delaying datagrams. Delays are
wall-clock: lockstep does not see them (it waits for every datagram), so a delay only shows in
real time; loss shows in both.
"""

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import Any

from egm_bridge import FaultProxy, FaultSettings, RwsClient, SensorEndpoint
from twin.controller import EGM_TICK_S, ControllerConfig, VirtualController
from twin.controller.rws import VirtualIrc5
from twin.pose import Pose
from twin.rehearsal.progress import Progress
from twin.robot import PartGeometry
from twin.teach import OnlineResult, OnlineSession, RwsProgramLink

LOOPBACK = "127.0.0.1"
PROXY_WAIT_S = 0.03
"""Lockstep through the fault proxy: how long each end waits for the other's datagram [s].
The proxy forwards in its own thread, so a datagram takes a moment to come through; one the
proxy dropped costs this much wall time, and the tick goes on without it (deterministic as
long as the proxy's hop stays well below it)."""


@dataclass(frozen=True)
class LinkFaults:
    """Faults of the EGM link, per direction, and the seed of their draws."""

    to_sensor: FaultSettings = field(default_factory=FaultSettings)
    to_controller: FaultSettings = field(default_factory=FaultSettings)
    seed: int = 0


@dataclass
class OnlineRig:
    """The running controller, its RWS client, the sensor and (with faults) the proxy."""

    controller: VirtualController
    rws: RwsClient
    sensor: SensorEndpoint
    proxy: FaultProxy | None
    realtime: bool

    def run(self, session: OnlineSession, duration_s: float, progress: bool) -> OnlineResult:
        """Run ``session`` for at most ``duration_s`` [s] (simulated in lockstep)."""
        if self.realtime:
            self.controller.serve()
            return session.run(self.sensor, duration_s)
        bar = Progress("online session", duration_s, progress)
        for tick in range(int(duration_s / EGM_TICK_S) + 1):
            proxied = self.proxy is not None and self.controller.egm.streaming()
            feedback = self.sensor.receive(PROXY_WAIT_S if proxied else 0.0)
            command = session.step(tick * EGM_TICK_S, feedback)
            if command is not None:
                self.sensor.send(command)
            if session.finished:
                break
            self.controller.tick()
            bar.update(tick * EGM_TICK_S)
        bar.close()
        return session.finish()

    def link_facts(self) -> dict[str, Any]:
        """What the sensor saw of the link (and what the proxy did to it), JSON-ready."""
        stats = self.sensor.statistics()
        facts: dict[str, Any] = {
            "feedback_messages": stats.messages,
            "feedback_seq_gaps": stats.seq_gaps,
            "feedback_out_of_order": stats.out_of_order,
            "feedback_duplicates": stats.duplicates,
            "commands_sent": stats.sent,
            "rejected_datagrams": stats.rejected,
        }
        if self.proxy is not None:
            counters = self.proxy.counters()
            for name, side in (
                ("to_sensor", counters.to_sensor),
                ("to_controller", counters.to_controller),
            ):
                facts[f"proxy_{name}_received"] = side.received
                facts[f"proxy_{name}_dropped"] = side.dropped
                facts[f"proxy_{name}_sent"] = side.sent
                facts[f"proxy_{name}_delay_mean_ms"] = side.delay_mean_ms
        return facts


@contextlib.contextmanager
def online_rig(
    scene: str,
    wobj: Pose,
    seed: int,
    realtime: bool,
    faults: LinkFaults | None = None,
    part: PartGeometry | None = None,
) -> Iterator[OnlineRig]:
    """Start the controller (Online Teaching program), RWS, the sensor and the proxy.

    ``wobj`` (the work object in the robot base frame) is written into the program; ``part``
    (a mesh part) is put in the scene.
    """
    with contextlib.ExitStack() as stack:
        sensor = stack.enter_context(SensorEndpoint(LOOPBACK, 0))
        controller_target = sensor.address
        proxy = None
        if faults is not None:
            proxy = FaultProxy(
                (LOOPBACK, 0), sensor.address, faults.to_sensor, faults.to_controller, faults.seed
            )
            stack.enter_context(proxy)
            controller_target = proxy.address
        config = ControllerConfig(scene=scene, part=part, seed=seed, lockstep=not realtime)
        if proxy is not None:
            config = replace(config, lockstep_reply_timeout_s=PROXY_WAIT_S)
        irc5 = stack.enter_context(
            VirtualIrc5(config, program="online-teaching", sensor_address=controller_target)
        )
        rws = stack.enter_context(RwsClient(irc5.base_url))
        RwsProgramLink(rws).set_work_object(wobj)
        yield OnlineRig(irc5.controller, rws, sensor, proxy, realtime)
