"""Many problems at once on any ``concurrent.futures`` executor: a local process pool by
default, a Dask cluster through ``client.get_executor()``. Tandem has no scheduler of its own."""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import sys
from typing import Any, Iterable, List, Optional, Union

from ._result import Problem, Result, Scenario, load_scenario

Item = Union[str, "os.PathLike[str]", Scenario, Problem]


def _name(item: Any) -> str:
    if isinstance(item, Scenario):
        return item.name
    if isinstance(item, Problem):
        return item.name or "problem"
    return os.fspath(item)


def _plan_item(item: Item, method: Optional[str], gridpoints: Optional[int]) -> Result:
    """Plans one item, in whatever process the executor runs it; a failure is a result."""
    try:
        if isinstance(item, Problem):
            return item.plan(method=method, gridpoints=gridpoints)
        scenario = item if isinstance(item, Scenario) else load_scenario(item)
        return scenario.plan(method=method, gridpoints=gridpoints)
    except Exception as e:  # a sweep collects failures as results
        return Result.failure(_name(item), f"{type(e).__name__}: {e}")


class _Progress:
    """A progress bar (tqdm when installed, else a counter line on stderr), or nothing."""

    def __init__(self, total: int, enabled: bool):
        self.bar = None
        self.done = 0
        self.total = total
        self.enabled = enabled
        if enabled:
            try:
                from tqdm.auto import tqdm

                self.bar = tqdm(total=total, desc="planning", unit="item")
            except ImportError:
                pass

    def step(self) -> None:
        self.done += 1
        if self.bar is not None:
            self.bar.update(1)
        elif self.enabled:
            print(f"\rplanning: {self.done}/{self.total}", end="", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.enabled and self.total:
            print(file=sys.stderr)


def sweep(
    items: Iterable[Item],
    executor: Optional[concurrent.futures.Executor] = None,
    *,
    method: Optional[str] = None,
    gridpoints: Optional[int] = None,
    progress: bool = True,
) -> List[Result]:
    """Plans every item and returns one :class:`Result` per item, in the items' order.

    Args:
        items: scenario or benchmark problem files (paths), loaded :class:`Scenario` objects
            or :class:`Problem` objects.
        executor: any ``concurrent.futures.Executor``: a ``ProcessPoolExecutor``, a
            ``ThreadPoolExecutor`` (planning releases the GIL), or a Dask cluster's
            ``client.get_executor()``. Default: a local process pool with one worker per
            core, shut down afterwards.
        method, gridpoints: override every item's planner and grid, as ``tandem solve``'s
            ``--method`` and ``--gridpoints``.
        progress: show a progress bar as results arrive.

    An item that fails (a file that does not parse, a worker that dies) gives a result with
    ``status == "error"`` and the message in ``reason``, not an exception.
    """
    items = list(items)
    own = executor is None
    if executor is None:
        # spawn: a forked child would inherit the parent's threads' locks.
        executor = concurrent.futures.ProcessPoolExecutor(
            max_workers=os.cpu_count() or 1, mp_context=multiprocessing.get_context("spawn")
        )
    results: List[Optional[Result]] = [None] * len(items)
    bar = _Progress(len(items), progress)
    try:
        futures = {
            executor.submit(_plan_item, item, method, gridpoints): i
            for i, item in enumerate(items)
        }
        for future in concurrent.futures.as_completed(futures):
            i = futures[future]
            try:
                results[i] = future.result()
            except Exception as e:  # the executor lost the task
                results[i] = Result.failure(_name(items[i]), f"{type(e).__name__}: {e}")
            bar.step()
    finally:
        bar.close()
        if own:
            executor.shutdown()
    return [r for r in results if r is not None]
