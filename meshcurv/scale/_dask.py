"""Tasks here or on a Dask client, with an optional progress bar (tqdm, if it is installed)."""

from __future__ import annotations

import uuid
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any


def progress_bar(iterable: Iterable, total: int, enabled: bool, desc: str, unit: str, **options):
    """``iterable`` under a tqdm bar when ``enabled`` and tqdm is installed, else itself."""
    if not enabled:
        return iterable
    try:
        from tqdm import tqdm
    except ImportError:  # optional: pip install "meshcurv[cli]"
        return iterable
    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=None, **options)


def completed_on_client(
    client, func: Callable, items: Sequence, name: str
) -> Iterator[tuple[int, Any]]:
    """Submit ``func(item)`` for every item; yield ``(index, future)`` as each one completes.

    The task keys are ``meshcurv-{name}-{token}-{index}``, with a fresh token per call, so
    tasks of two calls never share a key (nor a cached result).
    """
    from distributed import as_completed

    token = uuid.uuid4().hex[:8]
    keys = [f"meshcurv-{name}-{token}-{i}" for i in range(len(items))]
    futures = client.map(func, items, key=keys, pure=False)
    position = {f.key: i for i, f in enumerate(futures)}
    for future in as_completed(futures):
        yield position[future.key], future
