"""The ``skboostrange`` command line.

Subcommands:

- ``experiments``: the papers' experiments (as ``python -m skboostrange.experiments``);
- ``detect``: people detections from a bag, a CARMEN log or a scan CSV;
- ``places``: the place (room, corridor, doorway) of every scan of a recording;
- ``train-people``: a people detector from annotated bags;
- ``train-places``: a place classifier with one's own labelled maps;
- ``label-map``: a map_server map labelled room / corridor / doorway.

Reports go to stdout, progress to stderr (a bar on a terminal, plain lines otherwise,
nothing with ``-q``). Bad input ends with one line ``skboostrange CMD: error: ...``
naming the file, topic or argument, and exit code 2. Warnings (damage skipped, a
model's limits) are one line each, ``skboostrange CMD: warning: ...``.
"""

import argparse
import contextlib
import logging
import os
import sys
import time
import warnings
from pathlib import Path

__all__ = ["main"]

EXIT_BAD_INPUT = 2

# suffixes of the inputs of ``detect``; a folder is a ROS 2 bag
_BAG_SUFFIXES = (".bag", ".db3", ".mcap")
_CARMEN_SUFFIXES = (".log", ".log.gz", ".clf", ".clf.gz")
_CSV_SUFFIXES = (".csv", ".csv.gz")


class BadInput(ValueError):
    """An error in what the user gave: printed as one line, exit code 2."""


class Progress:
    """Progress on stderr: a tqdm bar on a terminal, a plain line every few seconds
    otherwise, nothing when quiet."""

    def __init__(self, what, *, unit, total=None, quiet=False, stream=None,
                 every=5.0):
        self.what, self.unit, self.total = what, unit, total
        self.quiet = quiet
        self.stream = sys.stderr if stream is None else stream
        self.every = every
        self.n = 0
        self.start = self._last = time.perf_counter()
        self._bar = None
        if not quiet and _isatty(self.stream):
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(total=total, unit=f" {unit}", desc=what,
                                 file=self.stream, leave=False, dynamic_ncols=True)

    def update(self, n):
        self.n += n
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(n)
            return
        now = time.perf_counter()
        if now - self._last >= self.every:
            self._last = now
            of = f" of {self.total}" if self.total else ""
            print(f"{self.what}: {self.n}{of} {self.unit}", file=self.stream, flush=True)

    @property
    def elapsed(self):
        return time.perf_counter() - self.start

    def close(self, message=None):
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if message and not self.quiet:
            print(message, file=self.stream, flush=True)


def _isatty(stream):
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _suffix(path):
    name = Path(path).name.lower()
    for suffixes in (_BAG_SUFFIXES, _CARMEN_SUFFIXES, _CSV_SUFFIXES):
        for s in suffixes:
            if name.endswith(s):
                return s
    return Path(path).suffix.lower()


def input_kind(path):
    """``"bag"``, ``"carmen"`` or ``"csv"`` from the input's name (a folder is a bag)."""
    path = Path(path)
    if not path.exists():
        raise BadInput(f"input {str(path)!r} does not exist.")
    if path.is_dir():
        return "bag"
    s = _suffix(path)
    if s in _BAG_SUFFIXES:
        return "bag"
    if s in _CARMEN_SUFFIXES:
        return "carmen"
    if s in _CSV_SUFFIXES:
        return "csv"
    raise BadInput(
        f"cannot tell the format of {str(path)!r} from its name: expected a ROS bag "
        f"({', '.join(_BAG_SUFFIXES)} or a ROS 2 bag folder), a CARMEN log "
        f"({', '.join(_CARMEN_SUFFIXES)}) or a scan CSV ({', '.join(_CSV_SUFFIXES)}).")


def iter_input_scans(path, *, topic=None, batch_size=1000, errors="raise"):
    """Batches of LaserScans from a bag, a CARMEN log or a scan CSV."""
    from skboostrange.scans import iter_carmen_log, iter_rosbag, iter_scan_csv

    kind = input_kind(path)
    if kind == "bag":
        return iter_rosbag(path, topic, annotation_topic=None, batch_size=batch_size,
                           errors=errors)
    if topic is not None:
        raise BadInput(f"--topic applies to ROS bags only; {str(path)!r} is a {kind} file.")
    if kind == "carmen":
        return iter_carmen_log(path, batch_size=batch_size, errors=errors)
    return iter_scan_csv(path, batch_size=batch_size, errors=errors)


class TableWriter:
    """Append tables to a CSV or Parquet file, written under a temporary name and
    moved into place only when complete (a failed run leaves no partial file behind).

    ``columns`` fixes the columns; ``None`` takes those of the first table written
    (``empty`` is then the table of a run without any)."""

    def __init__(self, path, fmt=None, *, columns=None, empty=None):
        self.path = Path(path)
        if fmt is None:
            fmt = "parquet" if self.path.suffix.lower() in (".parquet", ".pq") else "csv"
        if fmt not in ("csv", "parquet"):
            raise BadInput(f"--format must be csv or parquet; got {fmt!r}.")
        if not self.path.parent.is_dir():
            raise BadInput(f"the folder of --out {str(self.path)!r} does not exist.")
        self.fmt = fmt
        self.columns = None if columns is None else list(columns)
        self._empty = empty
        self.tmp = self.path.with_name(f".{self.path.name}.partial")
        self.n_rows = 0
        self._file = None
        self._parquet = None
        if fmt == "parquet":
            try:
                import pyarrow  # noqa: F401
                import pyarrow.parquet  # noqa: F401
            except ImportError as exc:
                raise BadInput("Parquet output needs pyarrow: pip install pyarrow, or "
                               "write CSV (--out FILE.csv).") from exc
        else:
            self._file = open(self.tmp, "w", newline="")
            if self.columns is not None:
                self._file.write(",".join(self.columns) + "\n")

    def write(self, frame):
        if self.columns is None:
            self.columns = list(frame.columns)
            if self.fmt == "csv":
                self._file.write(",".join(self.columns) + "\n")
        frame = frame[self.columns]
        self.n_rows += len(frame)
        if self.fmt == "csv":
            if len(frame):
                # pandas writes the shortest digits that read back to the same
                # float64 (32.9068, not 32.906799999999997): exact and readable
                frame.to_csv(self._file, header=False, index=False)
            return
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(frame, preserve_index=False)
        if self._parquet is None:
            self._parquet = pq.ParquetWriter(self.tmp, table.schema)
        self._parquet.write_table(table)

    def close(self):
        if self.columns is None or (self.fmt == "parquet" and self._parquet is None):
            # nothing written: the header, or an empty table with the schema
            self.write(self._empty())
        if self.fmt == "csv":
            self._file.close()
        else:
            self._parquet.close()
        os.replace(self.tmp, self.path)

    def abort(self):
        try:
            if self._file is not None:
                self._file.close()
            if self._parquet is not None:
                self._parquet.close()
        finally:
            self.tmp.unlink(missing_ok=True)


class DetectionWriter(TableWriter):
    """The detections of ``detect``: columns ``scan``, ``time``, ``x``, ``y``,
    ``score``."""

    COLUMNS = ["scan", "time", "x", "y", "score"]

    def __init__(self, path, fmt=None):
        from skboostrange._detect import _empty

        super().__init__(path, fmt, columns=self.COLUMNS, empty=_empty)



# ---------------------------------------------------------------- subcommands


def _cmd_experiments(args):
    from skboostrange.experiments.__main__ import main as run

    argv = list(args.names)
    if args.quick:
        argv.append("--quick")
    if args.data:
        argv += ["--data", args.data]
    if args.simulated:
        argv.append("--simulated")
    if args.output:
        argv += ["--output", args.output]
    if args.plots:
        argv += ["--plots", args.plots]
    argv += ["--seed", str(args.seed)]
    if args.verbose:
        argv.append("-" + "v" * args.verbose)
    if args.quiet:
        argv.append("--quiet")
    return run(argv)


def _cmd_detect(args):
    from skboostrange import PeopleDetector

    batches = iter_input_scans(args.input, topic=args.topic, batch_size=args.batch_size,
                               errors=args.errors)
    detector = PeopleDetector(args.model, args.threshold, beam_step=args.beam_step)
    writer = DetectionWriter(args.out, args.format)
    progress = Progress("detect", unit="scans", quiet=args.quiet)
    try:
        for batch in batches:
            writer.write(detector.update(batch))
            progress.update(batch.n_scans)
        writer.close()
    except BaseException:
        writer.abort()
        raise
    n = detector.n_scans_seen_
    rate = n / progress.elapsed if progress.elapsed > 0 else float("inf")
    progress.close(f"detect: {n} scans, {writer.n_rows} detections in "
                   f"{progress.elapsed:.2f} s ({rate:,.0f} scans/s) -> {args.out}")
    return 0


def _places_empty(model):
    """The table of ``places`` for an input without scans."""
    import pandas as pd

    classes = getattr(model, "classes_", ()) if hasattr(model, "predict_proba") else ()
    columns = ["scan", "time", "label", "returns", *(f"proba_{c}" for c in classes)]
    return pd.DataFrame({c: pd.Series(dtype=object if c == "label" else
                                      "int64" if c == "scan" else "float64")
                         for c in columns})


def _cmd_places(args):
    import numpy as np

    from skboostrange.labelling import _resolve_place_model, iter_classify_places

    if args.plot is not None:
        plot = Path(args.plot)
        if not plot.parent.is_dir():
            raise BadInput(f"the folder of --plot {str(plot)!r} does not exist.")
    batches = iter_input_scans(args.input, topic=args.topic, batch_size=args.batch_size,
                               errors=args.errors)
    # a model named: loaded (and its errors given) before any scan is read; None:
    # chosen by the first batch's field of view
    model = None if args.model is None else _resolve_place_model(args.model, None)
    writer = TableWriter(args.out, args.format, empty=lambda: _places_empty(model))
    progress = Progress("places", unit="scans", quiet=args.quiet)
    poses, labels, counts = [], [], {}
    try:
        for frame in iter_classify_places(batches, model, min_returns=args.min_returns,
                                          smooth=args.smooth):
            if args.plot is not None and "x" not in frame:
                raise BadInput(f"--plot draws the scans' poses, and {args.input!r} has "
                               f"none (a CARMEN log has its odometry; bags do not).")
            writer.write(frame)
            for name, n in frame["label"].value_counts().items():
                counts[name] = counts.get(name, 0) + int(n)
            if args.plot is not None:
                poses.append(frame[["x", "y"]].to_numpy())
                labels.append(frame["label"].to_numpy())
            progress.update(len(frame))
        writer.close()
    except BaseException:
        writer.abort()
        raise
    if args.plot is not None and poses:
        _plot_places(np.concatenate(poses), np.concatenate(labels), args)
    n = writer.n_rows
    shares = ", ".join(f"{name} {100 * c / n:.1f} %" for name, c in
                       sorted(counts.items(), key=lambda kv: -kv[1]))
    progress.close(f"places: {n} scans in {progress.elapsed:.2f} s"
                   + (f": {shares}" if n else "") + f" -> {args.out}")
    return 0


def _plot_places(poses, labels, args):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from skboostrange.plotting import plot_trajectory_classes

    ax = plot_trajectory_classes(poses, labels, title=Path(args.input).name)
    ax.figure.savefig(args.plot, dpi=110, bbox_inches="tight")
    plt.close(ax.figure)


@contextlib.contextmanager
def _trainer_progress(command, quiet):
    """The trainers' progress messages (the ``skboostrange.pretrained`` logger) as
    lines on stderr, unless quiet."""
    logger = logging.getLogger("skboostrange.pretrained")
    if quiet:
        yield
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(f"{command}: %(message)s"))
    old_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old_level)


def _cmd_train_people(args):
    from skboostrange.pretrained._train_people import train_from_bags

    out = Path(args.out)
    if not out.parent.is_dir():
        raise BadInput(f"the folder of --out {str(out)!r} does not exist.")
    for bag in [*args.bags, *args.negatives]:
        input_kind(bag)
    with _trainer_progress("train-people", args.quiet):
        table = train_from_bags(
            args.bags, negatives=args.negatives, out=out, topic=args.topic,
            annotation_topic=args.annotation_topic, radius=args.radius,
            n_estimators=args.n_estimators, cv=args.cv, random_state=args.seed,
            beam_step=args.beam_step, verbose=0 if args.quiet else 1)
    print(table.to_markdown(floatfmt=".3f"))
    if not args.quiet:
        print(f"train-people: model written to {out}", file=sys.stderr)
    return 0


def _cmd_train_places(args):
    from skboostrange.maps import load_labelled_map
    from skboostrange.pretrained._train_places import train_from_maps

    out = Path(args.out)
    if not out.parent.is_dir():
        raise BadInput(f"the folder of --out {str(out)!r} does not exist.")
    maps = {}
    for files in args.map:
        if len(files) > 2:
            raise BadInput(f"--map takes a map and its label image; got {len(files)} "
                           f"files: {' '.join(files)}.")
        yaml_path, labels = files[0], (files[1] if len(files) == 2 else None)
        name = Path(yaml_path).stem
        if name in maps:
            name = f"{name}_{len(maps) + 1}"
        maps[name] = load_labelled_map(yaml_path, labels)  # its errors name the file
    with _trainer_progress("train-places", args.quiet):
        table, _ = train_from_maps(maps, field_of_view=args.fov,
                                   data_home=args.ipa_data, out=out,
                                   n_plans=args.n_plans, n_estimators=args.n_estimators,
                                   verbose=0 if args.quiet else 1)
    print(table.to_markdown(floatfmt=".3f"))
    if not args.quiet:
        print(f"train-places: model written to {out}", file=sys.stderr)
    return 0


def _cmd_label_map(args):
    import numpy as np
    from PIL import Image

    from skboostrange import label_map
    from skboostrange.maps import load_labelled_map

    out = Path(args.out)
    if not out.parent.is_dir():
        raise BadInput(f"the folder of --out {str(out)!r} does not exist.")
    grid = load_labelled_map(args.map, resolution=args.resolution)
    if not np.any(grid.free):
        # an all-obstacle image is almost always an inverted one or the wrong file
        raise BadInput(f"{args.map}: no free cell to label (is the image inverted? "
                       f"map_server's negate flag).")
    progress = Progress("label-map", unit="cells", quiet=args.quiet)
    image = label_map(grid, args.model, stride=args.stride,
                      verbose=0 if args.quiet else 1)
    Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8)).save(out)
    counts = {v: int((image == v).sum()) for v in (77, 115, 179)}
    progress.close(f"label-map: {grid.shape[0]} x {grid.shape[1]} cells of "
                   f"{grid.resolution:g} m in {progress.elapsed:.1f} s: room "
                   f"{counts[77]}, corridor {counts[115]}, doorway {counts[179]} cells "
                   f"-> {out}")
    return 0


# ---------------------------------------------------------------- parser


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer; got {text!r}")
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer; got {text!r}")
    return value


def _non_negative_int(text):
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer; got {text!r}")
    return value


def _beam_step(text):
    if text == "auto":
        return text
    try:
        return _positive_int(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a positive integer; got "
                                         f"{text!r}") from None


def _finite_float(text):
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}")
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number; got {text!r}")
    return value


def _positive_float(text):
    value = _finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number; got {text!r}")
    return value


def _share(text):
    value = _finite_float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a share in [0, 1]; got {text!r}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with exit code 2 and one line (not the whole usage) for bad input."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def build_parser():
    from skboostrange import __version__

    parser = _Parser(
        prog="skboostrange",
        description="AdaBoost for 2D laser range data: the papers' experiments, people "
        "detection and place classification on recordings, training and map "
        "labelling.")
    parser.add_argument("--version", action="version", version=f"skboostrange {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def add(name, func, help_, description):
        p = sub.add_parser(name, help=help_, description=description)
        p.add_argument("-q", "--quiet", action="store_true", help="no progress output")
        p.set_defaults(func=func)
        return p

    # the arguments of the commands that stream a recording (detect, places)
    def add_input(p):
        p.add_argument("input", help="a .bag, .db3/.mcap or ROS 2 bag folder, CARMEN "
                       ".log[.gz] or scan .csv")
        p.add_argument("--topic", help="the sensor_msgs/LaserScan topic of a bag "
                       "(default: the only one)")

    def add_table_output(p):
        p.add_argument("--out", required=True, metavar="FILE",
                       help="output .csv or .parquet")
        p.add_argument("--format", choices=("csv", "parquet"),
                       help="output format (default: from the --out suffix)")

    def add_reading(p):
        p.add_argument("--batch-size", type=_positive_int, default=1000,
                       help="scans read at a time (default 1000)")
        p.add_argument("--errors", choices=("raise", "skip"), default="raise",
                       help="on a damaged record: stop (raise, default) or skip it and "
                       "go on")

    p = add("experiments", _cmd_experiments, "run the papers' experiments",
            "Reproduce the experiments of Arras et al. 2007 (people), Martinez Mozos et "
            "al. 2005 (places) and Stein et al. 2014 (leader) on the recorded data when "
            "present, else on the library's simulators; the reports go to stdout.")
    p.add_argument("names", nargs="*", metavar="NAME",
                   help="people, places, leader (default: all)")
    p.add_argument("--quick", action="store_true", help="small versions")
    p.add_argument("--data", metavar="DIR", help="folder of the recorded data")
    p.add_argument("--simulated", action="store_true", help="use the simulators only")
    p.add_argument("--output", metavar="FILE", help="also write the reports (Markdown)")
    p.add_argument("--plots", metavar="DIR",
                   help="also write the figures of each experiment as PNG files into DIR")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("-v", "--verbose", action="count", default=0,
                   help="the experiments' own progress messages (-vv: debug)")

    p = add("detect", _cmd_detect, "detect people in a recording",
            "People detections of every scan of a ROS 1/ROS 2 bag, a CARMEN log or a "
            "scan CSV, streamed (memory does not grow with the input). Output columns: "
            "scan (index in the input's order), time (the scan's stamp, s), x, y "
            "(sensor frame, m), score.")
    add_input(p)
    p.add_argument("--model", metavar="FILE", help="a .skops model, or people_fast for "
                   "the shipped single-stage model (default: the shipped people model)")
    p.add_argument("--threshold", type=_finite_float,
                   help="smallest score of a detection, 0-1 (default: the model's own)")
    p.add_argument("--beam-step", type=_beam_step, default="auto", metavar="K",
                   help="use every K-th beam (default auto: every beam, or every K-th "
                   "of a lidar finer than 0.25 degrees, which the models score better)")
    add_table_output(p)
    add_reading(p)

    p = add("places", _cmd_places, "classify the place of every scan of a recording",
            "The place (room, corridor or doorway) of every scan of a ROS 1/ROS 2 bag, a "
            "CARMEN log or a scan CSV, streamed. Each scan is resampled to the model's "
            "beams and classified on its own (or with the scans before it, --smooth). "
            "Output columns: scan, time, label, "
            "returns (share of the model's beams with a return), proba_<class>, and "
            "x, y, theta when the input has poses.")
    add_input(p)
    p.add_argument("--model", metavar="FILE",
                   help="a .skops place model, or places / places180 for a shipped one "
                   "(default: places for full-circle scans, places180 for the others, "
                   "which must cover -90 to 90 degrees)")
    p.add_argument("--min-returns", type=_share, default=0.1, metavar="SHARE",
                   help="scans with a smaller share of beams returning are labelled "
                   "unknown (default 0.1)")
    p.add_argument("--smooth", type=_positive_int, default=1, metavar="K",
                   help="average the probabilities over each scan and the K - 1 before "
                   "it: a steadier label (default 1: each scan alone; 3 cuts the label "
                   "changes by a quarter to a half at the same accuracy)")
    add_table_output(p)
    p.add_argument("--plot", metavar="PNG",
                   help="also draw the trajectory coloured by place (inputs with poses)")
    add_reading(p)

    p = add("train-people", _cmd_train_people, "train a people detector on bags",
            "Train the people detector of the shipped model on your own recordings: "
            "positives are the segments near the PoseArray annotations of each bag, "
            "negatives every segment of the --negatives bags. Prints cross-validated "
            "figures and writes a .skops model that `detect --model` takes.")
    p.add_argument("bags", nargs="+", metavar="BAG", help="bags with leg annotations")
    p.add_argument("--negatives", nargs="*", default=[], metavar="BAG",
                   help="bags without people (every segment is a negative)")
    p.add_argument("--topic", help="LaserScan topic (default: the only one)")
    p.add_argument("--annotation-topic", default="auto",
                   help="geometry_msgs/PoseArray topic of the leg positions (default: "
                   "the only PoseArray topic)")
    p.add_argument("--radius", type=_finite_float, default=0.1,
                   help="a segment within this distance (m) of an annotation is a leg")
    p.add_argument("--n-estimators", type=_positive_int, default=150,
                   help="boosting rounds of each stage (default 150, as the shipped "
                   "people model)")
    p.add_argument("--cv", type=_positive_int, default=5, help="folds (grouped by scan)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--beam-step", type=_beam_step, default="auto", metavar="K",
                   help="train on every K-th beam, as `detect --beam-step K` reads "
                   "the scans (default auto: lidars finer than 0.25 degrees are "
                   "thinned); detect with the same value")
    p.add_argument("--out", required=True, metavar="FILE", help="output .skops file")

    p = add("train-places", _cmd_train_places, "train a place classifier with your maps",
            "Train the shipped place model's configuration with your own labelled maps "
            "(occupancy YAML and a label image in the ipa encoding: 77 room, 115 "
            "corridor, 179 doorway) beside generated buildings. Each map is held out in "
            "turn first; the table of those figures goes to stdout. The .skops model "
            "works with `places --model` and, of the full circle, `label-map "
            "--model`.")
    p.add_argument("--map", nargs="+", action="append", required=True,
                   metavar="MAP [LABELS]",
                   help="a map_server YAML (or a map image of 0.05 m per pixel) and "
                   "its label image, which a YAML written by LabelledMap.save names "
                   "itself; repeat for more maps")
    p.add_argument("--fov", choices=("full", "front"), default="full",
                   help="the model's scans: the full circle (as places, default) or "
                   "the front half (as places180)")
    p.add_argument("--ipa-data", metavar="DIR",
                   help="a folder with places/ipa_maps: the six ipa maps join the "
                   "training set")
    p.add_argument("--n-plans", type=_non_negative_int, default=24,
                   help="generated buildings (default 24)")
    p.add_argument("--n-estimators", type=_positive_int, default=150,
                   help="boosting rounds (default 150, as the shipped models)")
    p.add_argument("--out", required=True, metavar="FILE", help="output .skops file")

    p = add("label-map", _cmd_label_map, "label a map room / corridor / doorway",
            "Label every free cell of a map_server map with a place classifier, in the "
            "ipa encoding (0 obstacle, 77 room, 115 corridor, 179 doorway).")
    p.add_argument("map", metavar="MAP.yaml",
                   help="map_server YAML file (or a map image, of --resolution)")
    p.add_argument("--out", required=True, metavar="FILE", help="output PNG")
    p.add_argument("--resolution", type=_positive_float, metavar="M",
                   help="metres per pixel, instead of the YAML's (a map image without "
                   "YAML: default 0.05, printed with the result); the scans are cast "
                   "at this scale, so a wrong one mislabels the map")
    p.add_argument("--model", metavar="FILE",
                   help="a .skops place model of the full circle, or places for the "
                   "shipped one (the default)")
    p.add_argument("--stride", type=_positive_int, default=5,
                   help="cast a scan every STRIDE cells, fill the rest (default 5)")
    return parser


def _warning_line(command):
    """A ``warnings.formatwarning`` for the command line: one line naming the command,
    not the library's source file and line, which mean nothing to its user."""
    def format_warning(message, category, filename, lineno, line=None):
        kind = "" if category is UserWarning else f" ({category.__name__})"
        return f"skboostrange {command}: warning{kind}: {message}\n"
    return format_warning


def main(argv=None):
    """Run the ``skboostrange`` command; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    # formatwarning, not showwarning: warnings recorded by a caller (pytest.warns,
    # catch_warnings(record=True)) are recorded as before
    previous_format = warnings.formatwarning
    warnings.formatwarning = _warning_line(args.command)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"skboostrange {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, TypeError, OSError, ImportError) as exc:
        # bad input (files, topics, arguments) is named by the library's errors
        message = str(exc) or type(exc).__name__
        if isinstance(exc, OSError) and exc.filename and exc.filename not in message:
            message = f"{exc.filename}: {message}"
        print(f"skboostrange {args.command}: error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        warnings.formatwarning = previous_format
