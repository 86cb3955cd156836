"""Scene files: a declarative schema, validation with one-line errors, typed read-only access.

A scene file is YAML. Its ``scene`` key names a built-in scene builder; every other key overrides
that scene's documented default. The schema is the single source of truth for keys, types,
allowed ranges, defaults and the documentation printed by ``python -m solver scenes --show``.

Errors are ``ConfigError`` with the dotted path of the offending field and what is allowed, so the
CLI can print one line and exit with status 2 before any output file exists.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A scene-file problem, reported as ``scene field 'a.b': <what is wrong and what is allowed>``."""

    def __init__(self, field: str, message: str):
        self.field = field
        self.message = message
        text = f"scene field '{field}': {message}" if field else message
        # one line whatever the document holds: keys and values may contain line breaks
        super().__init__(text.replace("\r", "\\r").replace("\n", "\\n"))


@dataclass(frozen=True)
class Field:
    """One leaf of the schema."""

    default: Any
    doc: str
    type: type | str = float  # float, int, str, bool, "floats" (a list of numbers, range per item) or "records" (a list of mappings)
    choices: tuple = ()
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    unit: str = ""
    item: dict | None = None  # schema of one record when type == "records"
    nullable: bool = False

    def describe_range(self) -> str:
        parts = []
        if self.choices:
            return "one of " + ", ".join(map(str, self.choices))
        if self.gt is not None:
            parts.append(f"> {self.gt:g}")
        if self.ge is not None:
            parts.append(f">= {self.ge:g}")
        if self.lt is not None:
            parts.append(f"< {self.lt:g}")
        if self.le is not None:
            parts.append(f"<= {self.le:g}")
        return " and ".join(parts)


Schema = dict  # name -> Field | Schema

#: default of a field that every document must give itself (probe positions, names)
REQUIRED = object()


class Section:
    """Read-only attribute access to a validated mapping (``cfg.resolution.dx``)."""

    __slots__ = ("_data", "_path")

    def __init__(self, data: dict, path: str = ""):
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "_path", path)

    def __getattr__(self, name: str):
        try:
            value = self._data[name]
        except KeyError:
            raise AttributeError(f"{self._path or 'scene'} has no field {name!r}") from None
        if isinstance(value, dict):
            return Section(value, f"{self._path}.{name}" if self._path else name)
        if isinstance(value, list):
            return [Section(v, f"{self._path}.{name}[{k}]") if isinstance(v, dict) else v for k, v in enumerate(value)]
        return value

    def __setattr__(self, name, value):
        raise AttributeError("configuration is read-only")

    def __getitem__(self, name):
        return self.__getattr__(name)

    def __contains__(self, name):
        return name in self._data

    def to_dict(self) -> dict:
        return json.loads(json.dumps(self._data))

    def to_json(self) -> str:
        return json.dumps(self._data, sort_keys=True)

    def __repr__(self):
        return f"Section({self._data!r})"


def defaults(schema: Schema) -> dict:
    out = {}
    for key, spec in schema.items():
        if isinstance(spec, dict):
            out[key] = defaults(spec)
        elif spec.default is not REQUIRED:
            out[key] = _copy(spec.default)
    return out


def with_defaults(schema: Schema, overrides: dict) -> Schema:
    """A copy of ``schema`` whose defaults at dotted paths are replaced (per-scene defaults)."""
    out = {k: (with_defaults(v, {}) if isinstance(v, dict) else v) for k, v in schema.items()}
    for dotted, value in overrides.items():
        keys = dotted.split(".")
        node = out
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = replace(node[keys[-1]], default=value)
    return out


def _copy(value):
    return json.loads(json.dumps(value))


_FLOAT_TEXT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _coerce(path: str, spec: Field, value):
    if value is None:
        if spec.nullable:
            return None
        raise ConfigError(path, f"must not be empty; {_expected(spec)}")
    kind = spec.type
    if kind == "records":
        if not isinstance(value, list):
            raise ConfigError(path, f"must be a list of mappings, got {type(value).__name__}")
        records = []
        for k, item in enumerate(value):
            if not isinstance(item, dict):
                raise ConfigError(f"{path}[{k}]", f"must be a mapping with keys {', '.join(spec.item)}")
            records.append(validate(item, spec.item, f"{path}[{k}]", fill_defaults=True))
        return records
    if kind == "floats":
        if not isinstance(value, list):
            raise ConfigError(path, f"must be a list of numbers, got {value!r}")
        item = replace(spec, type=float, nullable=False)
        return [_coerce(f"{path}[{k}]", item, v) for k, v in enumerate(value)]
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"must be true or false, got {value!r}")
        return value
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"must be text, got {value!r}; {_expected(spec)}")
        if spec.choices and value not in spec.choices:
            raise ConfigError(path, f"got {value!r}; allowed: {', '.join(map(str, spec.choices))}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            else:
                raise ConfigError(path, f"must be a whole number, got {value!r}; {_expected(spec)}")
    elif kind is float:
        # PyYAML reads 1e-3 (no dot) as text; accept any text that is a plain number.
        if isinstance(value, str) and _FLOAT_TEXT.match(value.strip()):
            value = float(value)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"must be a number, got {value!r}; {_expected(spec)}")
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(path, f"must be finite, got {value!r}")
    _check_range(path, spec, value)
    return value


def _expected(spec: Field) -> str:
    rng = spec.describe_range()
    unit = f" ({spec.unit})" if spec.unit else ""
    return f"expected {spec.type if isinstance(spec.type, str) else spec.type.__name__}{unit}" + (
        f" {rng}" if rng else ""
    )


def _check_range(path, spec: Field, value):
    bad = (
        (spec.gt is not None and not value > spec.gt)
        or (spec.ge is not None and not value >= spec.ge)
        or (spec.lt is not None and not value < spec.lt)
        or (spec.le is not None and not value <= spec.le)
        or (spec.choices and value not in spec.choices)
    )
    if bad:
        unit = f" {spec.unit}" if spec.unit else ""
        raise ConfigError(path, f"must be {spec.describe_range()}{unit}, got {value!r}")


def validate(document: dict, schema: Schema, path: str = "", fill_defaults: bool = True) -> dict:
    """Check ``document`` against ``schema``; return a complete mapping (defaults filled in)."""
    if not isinstance(document, dict):
        raise ConfigError(path, f"must be a mapping with keys {', '.join(schema)}")
    out = {}
    for key in document:
        if not isinstance(key, str) or key not in schema:
            where = f"{path}.{key}" if path else str(key)
            raise ConfigError(where, f"unknown key; allowed here: {', '.join(schema)}")
    for key, spec in schema.items():
        where = f"{path}.{key}" if path else key
        if isinstance(spec, dict):
            sub = document.get(key, {})
            if sub is None:
                sub = {}
            out[key] = validate(sub, spec, where, fill_defaults)
        elif key in document:
            out[key] = _coerce(where, spec, document[key])
        elif spec.default is REQUIRED:
            raise ConfigError(where, f"is required; {_expected(spec)}")
        else:
            out[key] = _copy(spec.default)
    return out


def set_dotted(document: dict, dotted: str, value, schema: Schema) -> None:
    """Apply one ``--set a.b.c=value`` override (the path must exist in the schema)."""
    keys = dotted.split(".")
    node, spec = document, schema
    for depth, key in enumerate(keys):
        if not isinstance(spec, dict) or key not in spec:
            where = ".".join(keys[: depth + 1])
            allowed = ", ".join(spec) if isinstance(spec, dict) else "(none: a leaf value)"
            raise ConfigError(where, f"unknown key in --set; allowed here: {allowed}")
        spec = spec[key]
        if depth == len(keys) - 1:
            node[key] = value
        else:
            if node.get(key) is None:  # absent, or a bare "tank:" line (YAML's empty value), which validate reads as {}
                node[key] = {}
            node = node[key]
            if not isinstance(node, dict):
                raise ConfigError(".".join(keys[: depth + 1]), "is not a section")


def parse_override(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise ConfigError("", f"--set takes key=value, got {text!r}")
    key, raw = text.split("=", 1)
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        value = raw
    return key.strip(), value


def read_yaml(path: Path) -> dict:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError("", f"scene file {str(path)!r} does not exist; give a YAML file or a built-in scene name") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise ConfigError("", f"cannot read scene file {str(path)!r}: {exc.__class__.__name__}") from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError("", f"scene file {str(path)!r} is not valid YAML{where}: {problem}") from None
    if document is None:
        document = {}
    if not isinstance(document, dict):
        raise ConfigError("", f"scene file {str(path)!r} must hold a mapping of keys, got {type(document).__name__}")
    return document


def commented_yaml(schema: Schema, values: dict, indent: int = 0) -> str:
    """The full scene as YAML with every key commented (for ``scenes --show``)."""
    lines = []
    pad = "  " * indent
    for key, spec in schema.items():
        if isinstance(spec, dict):
            lines.append(f"{pad}{key}:")
            lines.append(commented_yaml(spec, values[key], indent + 1))
            continue
        value = values[key]
        notes = [spec.doc]
        if spec.unit:
            notes.append(f"[{spec.unit}]")
        rng = spec.describe_range()
        if rng:
            notes.append(f"({rng})")
        if spec.type == "records":
            fields_doc = "; ".join(
                f"{k}: {f.doc}" + (f" [{f.unit}]" if f.unit else "") for k, f in spec.item.items()
            )
            lines.append(f"{pad}# {key}: {spec.doc}. Each entry: {fields_doc}")
            if value:
                lines.append(f"{pad}{key}:  # {len(value)} by default")
                for record in value:
                    lines.append(f"{pad}  - {_flow(record)}")
            else:
                lines.append(f"{pad}{key}: []  # none by default")
            continue
        lines.append(f"{pad}{key}: {_scalar(value)}  # {' '.join(notes)}")
    return "\n".join(lines)


def _scalar(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True).strip()
    return text.removesuffix("...").strip()


def _flow(record: dict) -> str:
    return "{" + ", ".join(f"{k}: {_scalar(v)}" for k, v in record.items()) + "}"
