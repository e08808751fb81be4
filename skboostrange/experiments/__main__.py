"""Run the papers' experiments: ``python -m skboostrange.experiments [--quick] [names]``.

With the recorded data present (``--data``, ``SKBOOSTRANGE_DATA`` or
``../shared/data``) the experiments run on it; otherwise on the library's simulators.
With ``--plots DIR`` the figures of each experiment are written to ``DIR`` as PNG
files (``people_precision_recall.png``, ``places_map.png``, ...). The reports
(Markdown) go to stdout, progress (the ``skboostrange.experiments``
logger) to stderr: which experiment runs and how long it took, and with ``-v`` the
experiments' own progress messages (``-vv`` adds DEBUG messages).
"""

import argparse
import logging
import sys
import time
from pathlib import Path

from skboostrange.experiments import (
    run_leader_experiment,
    run_people_experiment,
    run_places_experiment,
)
from skboostrange.experiments._figures import write_figures
from skboostrange.experiments._report import logger

EXPERIMENTS = {
    "people": run_people_experiment,
    "places": run_places_experiment,
    "leader": run_leader_experiment,
}


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python -m skboostrange.experiments",
        description="Reproduce the experiments of Arras et al. 2007 (people), "
        "Martinez Mozos et al. 2005 (places) and Stein et al. 2014 (leader).",
    )
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="experiments to run: people, places, leader (default: all)")
    parser.add_argument("--quick", action="store_true",
                        help="small versions that finish in about a minute each")
    parser.add_argument("--data", metavar="DIR", default=None,
                        help="folder of the recorded data (default: SKBOOSTRANGE_DATA "
                        "or ../shared/data)")
    parser.add_argument("--simulated", action="store_true",
                        help="use the simulators even when recorded data is present")
    parser.add_argument("--output", metavar="FILE", default=None,
                        help="also write the reports to this Markdown file")
    parser.add_argument("--plots", metavar="DIR", default=None,
                        help="also write the figures of each experiment as PNG files "
                        "into DIR (needs matplotlib)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log the experiments' progress to stderr (-vv: debug)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress on stderr, only the reports")
    args = parser.parse_args(argv)

    names = args.names or list(EXPERIMENTS)
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown:
        parser.error(f"unknown experiment {unknown[0]!r}; choose from {', '.join(EXPERIMENTS)}")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    logger.addHandler(handler)
    old_level = logger.level
    logger.setLevel(logging.WARNING if args.quiet
                    else logging.DEBUG if args.verbose > 1 else logging.INFO)
    try:
        texts = []
        for name in names:
            start = time.perf_counter()
            logger.info("== running the %s experiment ...", name)
            report = EXPERIMENTS[name](
                data_home=args.data, simulated=True if args.simulated else None,
                quick=args.quick, random_state=args.seed, verbose=args.verbose,
            )
            text = report.to_markdown()
            print(text, flush=True)
            logger.info("== %s: %.1f s", name, time.perf_counter() - start)
            texts.append(text)
            if args.plots:
                paths = write_figures(name, report, args.plots)
                logger.info("== %s: %d figures written to %s", name, len(paths), args.plots)
        if args.output:
            Path(args.output).write_text("\n\n".join(texts) + "\n")
            logger.info("reports written to %s", args.output)
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old_level)
    return 0


if __name__ == "__main__":
    sys.exit(main())
