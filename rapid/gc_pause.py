"""Pause Python's cyclic garbage collector while a large acyclic structure is built (speed).

Tokenizing or parsing a module allocates tens of thousands of tuples and nodes, none of them in
a reference cycle. Every 700 allocations the collector runs and rescans the young objects, and
every tenth run also the older ones, which costs 20-40 % of the work on a large module. The
collector is paused for the build and enabled again afterwards (unless it was already off), so a
build with an error leaves it as it was.
"""

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """Context manager: the cyclic garbage collector is off inside, as before afterwards."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
