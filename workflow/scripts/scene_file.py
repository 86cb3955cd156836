"""The study's generated scene files: YAML written under a temporary name, then renamed, so a rule
that fails leaves no partial scene for Snakemake to trust."""

from pathlib import Path

import yaml


def write_scene_file(path: Path, document: dict, header: str) -> None:
    """``document`` as YAML at ``path`` (keys in the order given), under a first comment line ``header``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(f"# {header}\n{yaml.safe_dump(document, sort_keys=False)}")
    tmp.replace(path)
