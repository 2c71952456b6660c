"""The density of many AIS files on a dask.distributed cluster, identical to the single-process grid.

Each worker reads its files (kept in worker memory as futures), the vessels' static reports from all
files are merged and sent back to every worker, and each file is filtered and linearly binned onto
the padded grid. The per-file counts are summed on the cluster and smoothed here by the same FFT
convolution as `kde_grid`: linear binning is additive, so the result equals the one-process grid up
to floating-point summation order.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from garrt_ais_sim.ais_readers import read_ais_file
from garrt_ais_sim.ais_records import AisFileData, ReadSummary, StaticReports, join_static
from garrt_enc.errors import InputError
from garrt_planner.density.build import (
    DensityParams,
    density_from_counts,
    frame_for,
    grid_spec_for,
    kept_positions,
    linear_binning,
    make_grid,
    padded_spec,
    resolve_bandwidth,
)
from garrt_planner.density.grid import DensityGrid

LOCAL_WORKERS = 2  # one per core of the target machine


def _static_of(data: AisFileData) -> StaticReports:
    return data.static


def _summary_of(data: AisFileData) -> tuple[ReadSummary, np.ndarray]:
    return data.summary, np.unique(data.positions.mmsi)


def _bin_file(
    data: AisFileData, static: StaticReports, params: DensityParams, bandwidth: tuple[float, float]
):
    """Counts of one file's N_D positions on the padded grid, and its filter counts."""
    frame = frame_for(params)
    east, north, counts = kept_positions(join_static(data.positions, static), params, frame)
    padded = padded_spec(grid_spec_for(params, frame), bandwidth, params.cut_sigma)
    return linear_binning(east, north, padded), counts


def _sum_bins(parts: list) -> tuple[np.ndarray, dict]:
    total = parts[0][0].copy()
    counts = dict(parts[0][1])
    for grid, part_counts in parts[1:]:
        total += grid
        for name, value in part_counts.items():
            counts[name] += value
    return total, counts


@contextmanager
def _connected(scheduler: str | None):
    """A client of the given scheduler, or of a new loopback LocalCluster closed afterwards."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="10s")
        except OSError as error:
            raise InputError(f"cannot reach the dask scheduler {scheduler}: {error}") from error
        with client:
            yield client
        return
    with (
        LocalCluster(
            n_workers=LOCAL_WORKERS,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def build_density_grids_dask(
    paths: Sequence[str | Path], variants: Sequence[DensityParams], scheduler: str | None = None
) -> tuple[list[DensityGrid], dict]:
    """One grid per DensityParams (e.g. several draughts) from the files, read once on the cluster.

    Bandwidths must be fixed in metres (data-driven selection would need every position in one place).
    Returns (grids, report) with the same report keys as the single-process path.
    """
    paths = [Path(p) for p in paths]
    if not paths:
        raise InputError("no AIS input files given")
    for params in variants:
        if isinstance(params.bandwidth_m, str):
            raise InputError("--engine dask needs a bandwidth in metres, not a selector")
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        raise InputError(f"no such AIS file(s): {missing}")
    timings = {}
    start = time.perf_counter()
    with _connected(scheduler) as client:
        timings["cluster"] = time.perf_counter() - start
        start = time.perf_counter()
        files = client.map(read_ais_file, [str(p) for p in paths], pure=False)
        statics = client.gather(client.map(_static_of, files))
        static = client.scatter(StaticReports.concatenate(statics), broadcast=True)
        summaries = client.gather(client.map(_summary_of, files))
        timings["read"] = time.perf_counter() - start
        start = time.perf_counter()
        binned = []
        for i, params in enumerate(variants):
            bandwidth = resolve_bandwidth(params, np.zeros(0), np.zeros(0))
            parts = client.map(
                _bin_file, files, static=static, params=params, bandwidth=bandwidth, pure=False
            )
            binned.append((bandwidth, client.submit(_sum_bins, parts).result()))
            print(f"garrt density: binned variant {i + 1}/{len(variants)} on dask", file=sys.stderr)
        timings["bin"] = time.perf_counter() - start
    start = time.perf_counter()
    grids, kept = [], []
    for params, (bandwidth, (counts, filter_counts)) in zip(variants, binned, strict=True):
        n = filter_counts["draught_at_least_min"]
        if n == 0:
            raise InputError(
                f"no AIS positions left after filtering (counts {filter_counts}): check --bbox, SOG, draught"
            )
        frame = frame_for(params)
        spec = grid_spec_for(params, frame)
        density = density_from_counts(counts, spec, n, bandwidth, params.cut_sigma)
        grids.append(make_grid(density, spec, frame, bandwidth, params, n, {"kept": filter_counts}))
        kept.append(filter_counts)
    timings["smooth"] = time.perf_counter() - start
    summary = ReadSummary()
    for part, _ in summaries:
        summary = summary.merge(part)
    summary.vessels = int(np.unique(np.concatenate([mmsi for _, mmsi in summaries])).size)
    return grids, {"summary": summary.as_dict(), "kept": kept, "timings_s": timings}
