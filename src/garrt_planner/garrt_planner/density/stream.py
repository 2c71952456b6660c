"""The density of an AIS archive read piece by piece: bounded memory, the grid of the in-memory KDE.

Every piece of the inputs (garrt_ais_sim.ais.readers.plan_pieces: byte ranges, compressed streams,
Parquet row groups) is read block by block. Each block's positions in R and V are projected,
linearly binned onto the padded grid of every draught class and added to that class's counts; the
convolution runs once at the end. Binning is additive, so the grid is the in-memory KDE up to the
order of floating-point sums, whatever the blocks, pieces, order or engine (numpy here, dask in
dask_engine: the same piece functions on a cluster).

Draught. A position that carries its own draught (CSV, Parquet rows) is binned at once. One that
does not needs its vessel's static reports from all inputs (garrt_ais_sim's VesselTimeline: the
vessel's smallest draught of the day, else of its latest earlier day, else of its first later
one). The first pass collects the timeline and counts such positions per vessel; afterwards only
the pieces holding such positions of vessels that reported a draught somewhere are read a second
time to bin them. Memory is one block, the counts grids, the timeline (one entry per vessel and day
with a report) and each piece's distinct MMSI of positions waiting for a draught: not the input.
"""

from __future__ import annotations

import time
import zlib
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from garrt_ais_sim.ais.readers import PIECE_BYTES, iter_blocks, plan_pieces, read_ais
from garrt_ais_sim.ais.records import AisFileData, ReadSummary, VesselTimeline
from garrt_ais_sim.ais.source import AisPiece
from garrt_enc.errors import InputError
from garrt_enc.local_frame import LocalFrame
from garrt_planner.density.build import (
    GridSpec,
    add_to_bins,
    build_density_grid,
    cell_weights,
    density_from_counts,
    frame_for,
    grid_spec_for,
    make_grid,
    padded_spec,
    region_and_speed,
    resolve_bandwidth,
)
from garrt_planner.density.grid import DensityGrid, inputs_key
from garrt_planner.density.params import DensityParams
from garrt_planner.density.progress import ReadProgress
from garrt_planner.density.projection import RegionProjection, region_projection
from garrt_planner.density.read_ahead import in_order, prefetched

DENSITY_FIELDS = ("mmsi", "t", "sog", "lat", "lon", "draught")  # what the density reads of each position
PLOT_SAMPLE = 200_000  # positions kept (a uniform random sample) for the figure's first panel
KEPT_NAMES = ("input", "in_region", "in_speed_range", "unknown_draught_excluded", "draught_at_least_min")
_INPUT, _REGION, _SPEED, _UNKNOWN, _KEPT = range(5)


@dataclass
class BinningPlan:
    """What every piece needs to bin its positions: the draught classes, their grid and kernel."""

    variants: tuple[DensityParams, ...]  # differing only in min_draught_m
    bandwidth: tuple[float, float]
    origin: tuple[float, float]  # (lat, lon) of the grid's frame
    sample_size: int = 0
    threads: bool = True  # all cores: pyarrow's CSV threads and a reading thread (one process), or one core (a dask worker)

    @classmethod
    def of(cls, variants: Sequence[DensityParams], sample_size: int = 0, threads: bool = True) -> BinningPlan:
        if not variants:
            raise InputError("no density to build")
        if not all(variants[0].same_but_draught(v) for v in variants):
            raise InputError("the densities built in one pass may differ only in their minimum draught")
        bandwidth = resolve_bandwidth(variants[0], np.zeros(0), np.zeros(0))
        frame = frame_for(variants[0])
        plan = cls(tuple(variants), bandwidth, (frame.origin_lat, frame.origin_lon), sample_size, threads)
        _ = plan.padded  # a grid too large is an error before anything is read
        return plan

    @property
    def base(self) -> DensityParams:
        return self.variants[0]

    @property
    def projection(self) -> RegionProjection:
        return region_projection(*self.origin, tuple(self.base.bbox_deg))

    @property
    def frame(self) -> LocalFrame:
        return self.projection.frame

    @cached_property
    def spec(self) -> GridSpec:
        return grid_spec_for(self.base, self.frame)

    @cached_property
    def padded(self) -> GridSpec:
        return padded_spec(self.spec, self.bandwidth, self.base.cut_sigma)

    @property
    def deep(self) -> np.ndarray:
        """Indices of the classes with D > 0 (those that need the draught)."""
        return np.flatnonzero([v.min_draught_m > 0 for v in self.variants])


@dataclass
class PartialDensity:
    """What some pieces add up to: counts per class on the padded grid, filter counts, the read
    summary, distinct vessels, the draught timeline and a random sample of positions for a figure.
    Partial densities of any pieces merge in any order into the same total."""

    counts: np.ndarray  # (classes, rows, cols) float64
    kept: np.ndarray  # (classes, 5) int64, KEPT_NAMES; "unknown" holds positions still waiting for a draught
    summary: ReadSummary = field(default_factory=ReadSummary)
    vessels: np.ndarray = field(default_factory=lambda: np.zeros(0, np.uint32))
    timelines: list[VesselTimeline] = field(default_factory=list)  # merged lazily: see `timeline`
    sample: tuple[np.ndarray, np.ndarray, np.ndarray] = field(default_factory=lambda: (np.zeros(0),) * 3)
    rows: int = 0  # positions read
    input_bytes: int = 0

    @classmethod
    def empty(cls, plan: BinningPlan) -> PartialDensity:
        padded = plan.padded
        return cls(
            np.zeros((len(plan.variants), padded.rows, padded.cols)),
            np.zeros((len(plan.variants), 5), np.int64),
        )

    @property
    def timeline(self) -> VesselTimeline:
        """The draught timeline of all the merged pieces."""
        if len(self.timelines) != 1:
            self.timelines = [VesselTimeline.concatenate(self.timelines)]
        return self.timelines[0]

    def merge(self, other: PartialDensity, sample_size: int) -> PartialDensity:
        self.counts += other.counts
        self.kept += other.kept
        self.summary = self.summary.merge(other.summary)
        self.vessels = np.union1d(self.vessels, other.vessels)
        self.timelines += other.timelines
        if len(self.timelines) > 1 and sum(map(len, self.timelines[1:])) > len(
            self.timelines[0]
        ):  # amortised
            self.timelines = [VesselTimeline.concatenate(self.timelines)]
        self.sample = _smallest_keys(self.sample, other.sample, sample_size)
        self.rows += other.rows
        self.input_bytes += other.input_bytes
        return self


def merged(parts: Iterable[PartialDensity], sample_size: int) -> PartialDensity:
    """The merge of partial densities (for a reduction step on a cluster)."""
    parts = iter(parts)
    total = next(parts)
    for part in parts:
        total.merge(part, sample_size)
    return total


def _smallest_keys(a: tuple, b: tuple, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The `size` entries of two (key, east, north) samples with the smallest keys: a uniform sample."""
    keys, east, north = (np.concatenate([x, y]) for x, y in zip(a, b, strict=True))
    if len(keys) > size:
        keep = np.argpartition(keys, size)[:size] if size else np.zeros(0, int)
        keys, east, north = keys[keep], east[keep], north[keep]
    return keys, east, north


@dataclass
class PieceResult:
    """A piece's first-pass result and the distinct MMSI of its positions that wait for a draught."""

    density: PartialDensity
    waiting: np.ndarray


Advance = Callable[[AisPiece, int, int], None]  # (piece, input bytes, rows) more done


def _blocks(piece: AisPiece, plan: BinningPlan) -> Iterator[AisFileData]:
    blocks = iter_blocks(piece, DENSITY_FIELDS, threads=plan.threads)
    return prefetched(blocks) if plan.threads else blocks


def first_pass(piece: AisPiece, plan: BinningPlan, advance: Advance | None = None) -> PieceResult:
    """Read a piece: bin what can be binned, collect its draught timeline and its waiting positions."""
    part = PartialDensity.empty(plan)
    waiting, timelines = [], []
    rng = np.random.default_rng(zlib.crc32(f"{piece.name}|{piece.start}|{piece.row_groups}".encode()))
    for block in _blocks(piece, plan):
        waiting.append(_bin_block(block, plan, part, rng))
        if len(plan.deep):
            timelines.append(block.static.timeline("draught"))
        part.input_bytes += block.input_bytes
        if advance is not None:
            advance(piece, block.input_bytes, len(block.positions))
    part.timelines = [VesselTimeline.concatenate(timelines)]
    return PieceResult(part, np.unique(np.concatenate(waiting)) if waiting else np.zeros(0, np.uint32))


def _bin_block(
    block: AisFileData, plan: BinningPlan, part: PartialDensity, rng: np.random.Generator
) -> np.ndarray:
    """Bin one block's positions into `part`; returns the MMSI of positions that wait for a draught."""
    p = block.positions
    part.summary = part.summary.merge(block.summary)
    part.rows += len(p)
    part.vessels = np.union1d(part.vessels, np.unique(p.mmsi))
    base = plan.base
    in_region, in_speed = region_and_speed(
        p.lon, p.lat, p.sog, base.bbox_deg, (base.sog_min_m_s, base.sog_max_m_s)
    )
    part.kept[:, _INPUT] += len(p)
    part.kept[:, _REGION] += int(np.count_nonzero(in_region))
    chosen = np.flatnonzero(in_speed)
    part.kept[:, _SPEED] += len(chosen)
    east, north = plan.projection.to_local(p.lon[chosen], p.lat[chosen])
    draught = p.draught[chosen]
    _bin_classes(plan, part, east, north, draught, shallow_too=True)
    if plan.sample_size:
        part.sample = _smallest_keys(part.sample, (rng.random(len(chosen)), east, north), plan.sample_size)
    unknown = np.isnan(draught)
    part.kept[plan.deep, _UNKNOWN] += int(np.count_nonzero(unknown))
    return p.mmsi[chosen[unknown]] if len(plan.deep) else np.zeros(0, np.uint32)


def _bin_classes(
    plan: BinningPlan,
    part: PartialDensity,
    east: np.ndarray,
    north: np.ndarray,
    draught: np.ndarray,
    shallow_too: bool,
) -> None:
    """Add positions of known draught to every class they belong to (D = 0 classes take all when
    shallow_too: a second pass adds only to the classes D > 0)."""
    padded = plan.padded
    index, fr, fc, inside = cell_weights(east, north, padded)
    draught_inside = draught if inside is None else draught[inside]
    for k, params in enumerate(plan.variants):
        counts = part.counts[k].reshape(-1)
        if params.min_draught_m > 0:
            deep = draught_inside >= params.min_draught_m  # NaN is not
            add_to_bins(counts, index[deep], fr[deep], fc[deep], padded)
            part.kept[k, _KEPT] += int(np.count_nonzero(draught >= params.min_draught_m))
        elif shallow_too:
            add_to_bins(counts, index, fr, fc, padded)
            part.kept[k, _KEPT] += len(east)


def second_pass(
    piece: AisPiece, plan: BinningPlan, timeline: VesselTimeline, advance: Advance | None = None
) -> PartialDensity:
    """Read a piece again and bin its positions that waited for a draught, now from the timeline."""
    part = PartialDensity.empty(plan)
    base = plan.base
    for block in _blocks(piece, plan):
        p = block.positions
        _, in_speed = region_and_speed(
            p.lon, p.lat, p.sog, base.bbox_deg, (base.sog_min_m_s, base.sog_max_m_s)
        )
        chosen = np.flatnonzero(in_speed & np.isnan(p.draught))
        draught, found = timeline.lookup(p.mmsi[chosen], p.t[chosen])
        chosen, draught = chosen[found], draught[found]
        part.kept[plan.deep, _UNKNOWN] -= len(chosen)  # no longer waiting: binned or shallower than D
        east, north = plan.projection.to_local(p.lon[chosen], p.lat[chosen])
        _bin_classes(plan, part, east, north, draught, shallow_too=False)
        part.input_bytes += block.input_bytes
        if advance is not None:
            advance(piece, block.input_bytes, len(p))
    return part


def pieces_to_read_again(waiting: Sequence[np.ndarray], timeline: VesselTimeline) -> list[int]:
    """Indices of the pieces whose waiting positions (their MMSI) include vessels with a draught."""
    known = timeline.vessels()
    return [
        k for k, mmsi in enumerate(waiting) if len(mmsi) and np.isin(mmsi, known, assume_unique=True).any()
    ]


def finish(plan: BinningPlan, total: PartialDensity) -> tuple[list[DensityGrid], list[dict]]:
    """Smooth each class's counts into its normalised grid; the grids and their filter counts."""
    spec, frame = plan.spec, plan.frame
    grids, kept = [], []
    for k, params in enumerate(plan.variants):
        counts = dict(zip(KEPT_NAMES, (int(v) for v in total.kept[k]), strict=True))
        n = counts["draught_at_least_min"]
        if n == 0:
            raise InputError(
                f"no AIS positions left after filtering (counts {counts}): check --bbox, SOG, draught"
            )
        density = density_from_counts(total.counts[k], spec, n, plan.bandwidth, params.cut_sigma)
        grids.append(make_grid(density, spec, frame, plan.bandwidth, params, n, {"kept": counts}))
        kept.append(counts)
    return grids, kept


def build_density_grids(
    paths: Sequence[str | Path],
    variants: Sequence[DensityParams],
    progress: bool = False,
    sample_size: int = 0,
    piece_bytes: int = PIECE_BYTES,
) -> tuple[list[DensityGrid], dict]:
    """One grid per DensityParams (e.g. several draughts) from the AIS files, in one process.

    Returns (grids, report): the report has the read `summary`, the filter counts `kept` of each
    grid, `timings_s`, `pieces`, `pieces_read_again`, and `sample` ((east, north) of at most
    sample_size positions in R and V, for a figure). A data-driven bandwidth (a selector) needs
    every position at once: those inputs are read into memory.
    """
    if any(isinstance(v.bandwidth_m, str) for v in variants):
        return _in_memory(paths, variants, sample_size)
    start = time.perf_counter()
    pieces = plan_pieces(paths, piece_bytes)  # every file checked first
    plan = BinningPlan.of(variants, sample_size)
    bar = ReadProgress(pieces, "reading", progress)
    total, waiting = PartialDensity.empty(plan), []
    try:  # summed as read: memory holds read_ahead.READERS + 1 pieces' counts besides the total
        for piece, result in in_order(lambda piece: first_pass(piece, plan, bar.advance), pieces):
            total.merge(result.density, sample_size)
            waiting.append(result.waiting)
            bar.piece_done(piece)
    finally:
        bar.close()
    timings = {"read_bin": time.perf_counter() - start}
    timeline = total.timeline  # merged once here: the readers' threads only look it up
    again = [pieces[k] for k in pieces_to_read_again(waiting, timeline)]
    start = time.perf_counter()
    bar = ReadProgress(again, "second pass (draught)", progress)
    try:
        for piece, part in in_order(lambda piece: second_pass(piece, plan, timeline, bar.advance), again):
            total.merge(part, sample_size)
            bar.piece_done(piece)
    finally:
        bar.close()
    timings["second_pass"] = time.perf_counter() - start
    return assemble(plan, total, paths, timings, pieces, again)


def assemble(
    plan: BinningPlan,
    total: PartialDensity,
    paths: Sequence[str | Path],
    timings: dict,
    pieces: Sequence[AisPiece],
    again: Sequence,  # the pieces read a second time (or their indices)
) -> tuple[list[DensityGrid], dict]:
    """Grids and report from the merged passes (both engines)."""
    start = time.perf_counter()
    grids, kept = finish(plan, total)
    timings["smooth"] = time.perf_counter() - start
    summary = total.summary
    summary.files = [str(p) for p in paths]
    summary.vessels = len(total.vessels)
    report = {
        "summary": summary.as_dict(),
        "kept": kept,
        "timings_s": timings,
        "pieces": len(pieces),
        "pieces_read_again": len(again),
        "rows": total.rows,
        "input_bytes": sum(p.size for p in pieces),
        "sample": total.sample[1:],
    }
    return grids, report


def _in_memory(
    paths: Sequence[str | Path], variants: Sequence[DensityParams], sample_size: int
) -> tuple[list[DensityGrid], dict]:
    """read_ais + build_density_grid per class (for data-driven bandwidths)."""
    start = time.perf_counter()
    records, summary = read_ais(paths)
    timings = {"read": time.perf_counter() - start}
    grids, kept = [], []
    for params in variants:
        grid, report = build_density_grid(records, params)
        grids.append(grid)
        kept.append(report["kept"])
    timings["kde"] = time.perf_counter() - start - timings["read"]
    base = variants[0]
    _, in_speed = region_and_speed(
        records.lon, records.lat, records.sog, base.bbox_deg, (base.sog_min_m_s, base.sog_max_m_s)
    )
    east, north = frame_for(base).to_local(records.lon[in_speed], records.lat[in_speed])
    if len(east) > sample_size:
        pick = np.random.default_rng(0).choice(len(east), sample_size, replace=False)
        east, north = east[pick], north[pick]
    report = {"summary": summary.as_dict(), "kept": kept, "timings_s": timings, "rows": len(records),
              "sample": (east, north)}  # fmt: skip
    return grids, report


def build_density_grid_from_files(
    paths: Sequence[str | Path], params: DensityParams
) -> tuple[DensityGrid, dict]:
    """The grid of one DensityParams from AIS files; the report's `kept` is that grid's counts."""
    grids, report = build_density_grids(paths, [params])
    grids[0].metadata["inputs_key"] = inputs_key(paths, params.as_dict())
    return grids[0], {**report, "kept": report["kept"][0]}


def cached_density_grid(
    cache_dir: str | Path, paths: Sequence[str | Path], params: DensityParams
) -> tuple[DensityGrid, bool]:
    """The grid for these AIS files and DensityParams, from cache_dir when nothing changed.

    Returns (grid, reused). The key covers every input file's path, size and modification time
    and all parameters, so a changed file or parameter builds a new grid.
    """
    cache_dir = Path(cache_dir)
    key = inputs_key(paths, params.as_dict())
    path = cache_dir / f"density-{key[:24]}.npz"
    if path.exists():
        try:
            return DensityGrid.load_npz(path), True
        except InputError:
            pass  # a damaged cache entry is rebuilt
    grid, _ = build_density_grid_from_files(paths, params)
    cache_dir.mkdir(parents=True, exist_ok=True)
    grid.save_npz(path)
    return grid, False
