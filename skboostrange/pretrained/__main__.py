"""Regenerate the shipped model files: ``python -m skboostrange.pretrained [NAME ...]``.

Each model ``NAME`` has a training module ``_train_NAME`` in this package with a
function ``train(out_dir, *, data_home=None, verbose=0)`` that writes
``NAME.skops`` into ``out_dir`` (deterministic, seeded) and returns its validation
table (see :mod:`skboostrange.pretrained._common`). Without names every model is
trained.
"""

import argparse
import importlib
import logging
import pkgutil
import sys
from pathlib import Path

import skboostrange.pretrained as _pkg


def _trainers():
    return sorted(m.name[len("_train_"):] for m in pkgutil.iter_modules(_pkg.__path__)
                  if m.name.startswith("_train_"))


def main(argv=None):
    names = _trainers()
    parser = argparse.ArgumentParser(
        prog="python -m skboostrange.pretrained",
        description="Train the shipped models again, deterministically.")
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help=f"models to train (default: all of {names})")
    parser.add_argument("--out", default=str(Path(_pkg.__file__).parent),
                        help="folder for the .skops files (default: the package)")
    parser.add_argument("--data", default=None, help="folder of the recorded data")
    parser.add_argument("-v", "--verbose", action="count", default=1)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(message)s", stream=sys.stderr)
    for name in args.names or names:
        if name not in names:
            parser.error(f"unknown model {name!r}; known: {names}")
        mod = importlib.import_module(f"skboostrange.pretrained._train_{name}")
        table = mod.train(Path(args.out), data_home=args.data, verbose=args.verbose)
        print(f"## {name}\n")
        print(table.to_markdown() if hasattr(table, "to_markdown") else table)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
