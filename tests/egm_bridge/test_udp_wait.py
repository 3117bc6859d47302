"""``egm_bridge.udp.wait_readable``: block, or poll for a while first, on a real loopback socket."""

import socket
import time

import pytest

from egm_bridge.udp import open_udp_socket, wait_readable


@pytest.fixture
def receiver():
    sock = open_udp_socket(("127.0.0.1", 0))
    yield sock
    sock.close()


@pytest.mark.parametrize("spin_s", [0.0, 0.002, 0.5])
def test_an_empty_socket_times_out_after_the_timeout_whatever_the_spin(receiver, spin_s):
    start = time.perf_counter()
    assert not wait_readable(receiver, 0.02, spin_s)
    elapsed = time.perf_counter() - start
    assert 0.02 <= elapsed < 0.5  # the spin never outlasts the timeout


@pytest.mark.parametrize("spin_s", [0.0, 0.002])
def test_a_queued_datagram_is_readable_at_once_and_not_read(receiver, spin_s):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sender:
        sender.sendto(b"x", receiver.getsockname())
        assert wait_readable(receiver, 1.0, spin_s)
        assert receiver.recvfrom(16)[0] == b"x"  # still queued: wait_readable reads nothing
