"""Tables and figures written atomically: under a temporary name in the target folder, then
renamed, so a failed or interrupted rule never leaves a partial file for Snakemake to trust."""

from __future__ import annotations

import os
from pathlib import Path


def _temporary(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path.with_name(f".{path.stem}.tmp-{os.getpid()}{path.suffix}")


def write_csv(table, path, float_format: str = "%.6g") -> None:
    path = Path(path)
    tmp = _temporary(path)
    table.to_csv(tmp, index=False, float_format=float_format)
    os.replace(tmp, path)


def save_figure(fig, path, dpi: int = 120) -> None:
    import matplotlib.pyplot as plt

    path = Path(path)
    tmp = _temporary(path)
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    os.replace(tmp, path)


def table_command(prog: str, description: str, runs_help: str, compare) -> callable:
    """A ``main(argv)`` that concatenates ``compare(run)`` over the runs given and writes the CSV."""

    def main(argv=None) -> int:
        import argparse

        import pandas as pd

        parser = argparse.ArgumentParser(prog=prog, description=description)
        parser.add_argument("runs", nargs="+", type=Path, help=runs_help)
        parser.add_argument("-o", "--output", type=Path, required=True, help="CSV table to write")
        args = parser.parse_args(argv)
        write_csv(pd.concat([compare(p) for p in args.runs], ignore_index=True), args.output)
        return 0

    return main
