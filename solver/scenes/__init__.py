"""Built-in scenes: one module each, with NAME, SUMMARY, SCHEMA and build(config) -> Scene."""

from pathlib import Path

from ..config import ConfigError, Section, commented_yaml, defaults, parse_override, read_yaml, set_dotted, validate
from . import dam_break, standing_wave, still_water, sway_section, wave_tank

SCENES = {m.NAME: m for m in (still_water, standing_wave, dam_break, wave_tank, sway_section)}


def scene_module(name: str):
    try:
        return SCENES[name]
    except KeyError:
        raise ConfigError("scene", f"unknown scene {name!r}; allowed: {', '.join(SCENES)}") from None


def load_config(source: str, overrides: list[str] = ()) -> Section:
    """Validated configuration from a scene file path or a built-in scene name, plus --set overrides."""
    path = Path(source)
    if source in SCENES and not path.exists():
        document = {"scene": source}
    else:
        if path.suffix.lower() not in (".yaml", ".yml") and not path.exists():
            raise ConfigError("", f"{source!r} is neither a scene file nor a built-in scene; built-in scenes: {', '.join(SCENES)}")
        document = read_yaml(path)
    if "scene" not in document:
        raise ConfigError("scene", f"is required: name the built-in scene this file configures ({', '.join(SCENES)})")
    if not isinstance(document["scene"], str):
        raise ConfigError("scene", f"must be text naming a built-in scene ({', '.join(SCENES)}), got {document['scene']!r}")
    module = scene_module(document["scene"])
    for text in overrides:
        key, value = parse_override(text)
        set_dotted(document, key, value, module.SCHEMA)
    return Section(validate(document, module.SCHEMA))


def build_scene(cfg: Section):
    return scene_module(cfg.scene).build(cfg)


def default_scene_text(name: str) -> str:
    module = scene_module(name)
    header = f"# {name}: {module.SUMMARY}\n# Every key below is optional in a scene file except `scene`; shown are the defaults.\n"
    return header + commented_yaml(module.SCHEMA, defaults(module.SCHEMA)) + "\n"
