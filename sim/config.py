"""Loading system parameters from TOML: the embedded baseline plus user overrides.

A user file may override any subset of the baseline (``base = "xv15-two-blade"`` is implied; ``base`` may name
another embedded configuration). Unknown keys, wrong types, missing values, NaN and non-physical values raise
``ConfigError`` naming the key and the file. Dimensional values carry units (``"12.5 ft"``) unless the file declares
``unit_system = "SI"``, in which case bare numbers are SI.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import tomllib
import typing
from dataclasses import dataclass
from enum import Enum
from importlib import resources
from pathlib import Path

import numpy as np

from sim.errors import BeamModelError, ConfigError
from sim.parameters import (
    AirParameters,
    BladeParameters,
    Check,
    ElasticBladeParameters,
    PylonParameters,
    RigidBladeParameters,
    RotorParameters,
    SectionTable,
    Spec,
    SystemParameters,
    WingParameters,
)
from sim.structure.rotating_beam import xv15_section_properties
from sim.units import SI_UNIT_NAMES, UnitError, angle_to_si, to_si

BASELINE_NAME = "xv15-two-blade"
EMBEDDED_PREFIX = "embedded:"  # a section table shipped with the package, e.g. "embedded:xv15_blade_camrad_deck.csv"
_GROUPS: dict[str, type] = {
    "rotor": RotorParameters,
    "blade": BladeParameters,
    "elastic_blade": ElasticBladeParameters,
    "rigid_blade": RigidBladeParameters,
    "wing": WingParameters,
    "pylon": PylonParameters,
    "air": AirParameters,
}
_TOP_LEVEL_KEYS = {"name", "base", "unit_system"} | set(_GROUPS)


@dataclass(frozen=True)
class LoadedConfig:
    """Parameters together with the merged TOML text they were built from (stored in recordings)."""

    parameters: SystemParameters
    merged_toml: str
    sources: tuple[str, ...]


def embedded_config_names() -> tuple[str, ...]:
    data = resources.files("sim") / "data"
    return tuple(sorted(p.name[: -len(".toml")] for p in data.iterdir() if p.name.endswith(".toml")))


def _read_embedded(name: str, asked_by: str | None = None) -> tuple[dict, str]:
    data = resources.files("sim") / "data" / f"{name}.toml"
    if not data.is_file():
        raise ConfigError(
            f"{asked_by or '<base>'}: 'base' names no embedded configuration {name!r}; available: "
            f"{', '.join(embedded_config_names())}"
        )
    text = data.read_text(encoding="utf-8")
    return tomllib.loads(text), f"<embedded {name}>"


def _parse_text(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{source}: not valid TOML: {error}") from None


def _read_file(path: Path) -> dict:
    try:
        data = path.read_bytes()
    except OSError as error:
        raise ConfigError(f"cannot read configuration file {path}: {error.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise ConfigError(f"{path}: not a TOML configuration: byte {error.start} is not UTF-8 text "
                          "(a binary file, or a text file in another encoding: save it as UTF-8)") from None
    if "\x00" in text:
        raise ConfigError(f"{path}: not a TOML configuration: it holds NUL bytes (a binary file)")
    return _parse_text(text, str(path))


def load_config(path: str | Path | None = None, overrides: dict | None = None) -> LoadedConfig:
    """Load the baseline, apply the user file at ``path`` (if any) and then ``overrides`` (nested dict).

    ``overrides`` uses the same keys as the TOML file (used by parametric studies, e.g.
    ``{"wing": {"torsion_stiffness_factor": 0.8}}``).
    """
    if path is None:
        return _load(None, None, Path.cwd(), overrides)
    path = Path(path)
    return _load(_read_file(path), str(path), path.resolve().parent, overrides, default_name=path.stem)


def load_config_text(text: str, source: str, overrides: dict | None = None) -> LoadedConfig:
    """Load a configuration held as TOML text (a merged configuration stored in a recording or a result file);
    ``source`` names it in the messages. Relative section-table paths are read from the working directory."""
    return _load(_parse_text(text, source), source, Path.cwd(), overrides)


def _load(user: dict | None, source_user: str | None, user_directory: Path, overrides: dict | None, *,
          default_name: str | None = None) -> LoadedConfig:
    """The merged configuration; its name is the last ``name`` set (base, user file), except that a user file
    without one is named ``default_name`` (its file name without the suffix): a configuration that changes the
    baseline is not shown under the baseline's name."""
    if user is not None:
        unknown = set(user) - _TOP_LEVEL_KEYS
        if unknown:
            raise ConfigError(
                f"{source_user}: unknown key(s) {', '.join(sorted(unknown))}; allowed top-level keys are "
                f"{', '.join(sorted(_TOP_LEVEL_KEYS))}"
            )
        if not any(key in _GROUPS or key == "base" for key in user):
            raise ConfigError(
                f"{source_user}: the file sets no parameter (no [rotor], [blade], [wing] ... table): it would "
                "silently reproduce its base configuration; give no --config for the baseline"
            )
    user = user or {}
    base_name = user.get("base", BASELINE_NAME)
    if not isinstance(base_name, str):
        raise ConfigError(f"{source_user}: 'base' must be the name of an embedded configuration")
    base, source_base = _read_embedded(base_name, source_user)
    raw_sources = [(base, source_base, Path(str(resources.files("sim") / "data")))]
    if source_user is not None:
        raw_sources.append((user, source_user, user_directory))
    if overrides:
        raw_sources.append((overrides, "<overrides>", Path.cwd()))

    merged: dict = {}
    origin: dict[tuple[str, str], tuple[str, str | None, Path]] = {}
    name = base_name
    for raw, source, directory in raw_sources:
        unit_system = raw.get("unit_system")
        if unit_system not in (None, "SI", "explicit"):
            raise ConfigError(f"{source}: unit_system must be \"SI\" or \"explicit\", not {unit_system!r}")
        if "name" in raw:
            name = raw["name"]
        elif raw is user and default_name is not None:
            name = default_name
        for group, values in raw.items():
            if group in ("name", "base", "unit_system"):
                continue
            if group not in _GROUPS:
                raise ConfigError(f"{source}: unknown table [{group}]; allowed: {', '.join(_GROUPS)}")
            if not isinstance(values, dict):
                raise ConfigError(f"{source}: '{group}' must be a table [{group}]")
            allowed = {f.name for f in dataclasses.fields(_GROUPS[group])}
            for key, value in values.items():
                if key not in allowed:
                    raise ConfigError(
                        f"{source}: unknown key '{group}.{key}'; allowed keys of [{group}]: {', '.join(sorted(allowed))}"
                    )
                merged.setdefault(group, {})[key] = _portable_value(group, key, value, unit_system, directory)
                origin[(group, key)] = (source, unit_system, directory)

    groups = {}
    for group, cls in _GROUPS.items():
        groups[group] = _build_group(group, cls, merged.get(group, {}), origin)
    blade_values = dict(groups["blade"])
    table_source, _, table_dir = origin[("blade", "section_table")]
    blade_values["section_table"] = _load_section_table(
        merged["blade"]["section_table"], table_dir, blade_values["property_scale"], table_source
    )
    parameters = SystemParameters(
        name=str(name),
        rotor=RotorParameters(**groups["rotor"]),
        blade=BladeParameters(**blade_values),
        elastic_blade=ElasticBladeParameters(**groups["elastic_blade"]),
        rigid_blade=RigidBladeParameters(**groups["rigid_blade"]),
        wing=WingParameters(**groups["wing"]),
        pylon=PylonParameters(**groups["pylon"]),
        air=AirParameters(**groups["air"]),
    )
    _check_consistency(parameters, origin)
    sources = tuple(s for _, s, _ in raw_sources)
    return LoadedConfig(parameters, _dump_toml(str(name), merged), sources)


def parameter_spec(key: str) -> Spec:
    """The ``Spec`` (quantity kind for units, check) of a configuration key ``"table.key"``; ConfigError if unknown."""
    group, _, name = key.partition(".")
    if group not in _GROUPS:
        raise ConfigError(f"{key!r}: unknown table {group!r}; give table.key with a table of {', '.join(_GROUPS)}")
    for f in dataclasses.fields(_GROUPS[group]):
        if f.name == name:
            return f.metadata["spec"]
    allowed = ", ".join(sorted(f.name for f in dataclasses.fields(_GROUPS[group])))
    raise ConfigError(f"{key!r}: unknown key of [{group}]; allowed: {allowed}")


def _build_group(group: str, cls: type, values: dict, origin: dict) -> dict:
    hints = typing.get_type_hints(cls)
    built = {}
    for f in dataclasses.fields(cls):
        if f.name not in values:
            raise ConfigError(f"missing value '{group}.{f.name}' (no file sets it)")
        source, unit_system, _ = origin[(group, f.name)]
        built[f.name] = _convert(values[f.name], hints[f.name], f.metadata["spec"], f"{group}.{f.name}", source, unit_system)
    return built


def _convert(value, hint, field_spec: Spec, key: str, source: str, unit_system: str | None):
    where = f"{source}: '{key}'"
    if hint is SectionTable:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be the file name of a section table (CSV)")
        return value
    if isinstance(hint, type) and issubclass(hint, Enum):
        allowed = ", ".join(repr(m.value) for m in hint)
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be one of {allowed}")
        try:
            return hint(value)
        except ValueError:
            raise ConfigError(f"{where} is {value!r}; must be one of {allowed}") from None
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where} must be true or false, not {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, not {value!r}")
        _check(float(value), field_spec.check, where, value)
        return value
    if typing.get_origin(hint) is tuple:
        if not isinstance(value, list) or not value:
            raise ConfigError(f"{where} must be a non-empty list of numbers")
        numbers = tuple(_number(v, where) for v in value)
        return numbers
    if hint is float:
        number = _quantity(value, field_spec, where, unit_system)
        _check(number, field_spec.check, where, value)
        return number
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where} must be a string")
        return value
    raise ConfigError(f"{where}: unsupported type {hint}")


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} must be a number, not {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ConfigError(f"{where} is {value!r}; must be finite")
    return number


def _quantity(value, field_spec: Spec, where: str, unit_system: str | None) -> float:
    if field_spec.kind is None:
        if isinstance(value, str):
            raise ConfigError(f"{where} is a pure number; give it without a unit, not {value!r}")
        return _number(value, where)
    if isinstance(value, str):
        try:
            number = to_si(value, field_spec.kind)
        except UnitError as error:
            raise ConfigError(f"{where}: {error}") from None
        if not math.isfinite(number):
            raise ConfigError(f"{where} is {value!r}; must be finite")
        return number
    if unit_system == "SI":
        return _number(value, where)
    raise ConfigError(
        f"{where} is the bare number {value!r}: give its unit (e.g. \"{value} m\") or declare "
        f"unit_system = \"SI\" at the top of the file"
    )


def _check(number: float, check: Check, where: str, given) -> None:
    """``number`` (SI) passes ``check``; the message shows the value as the file gave it (its own units)."""
    ok = {
        Check.ANY: True,
        Check.POSITIVE: number > 0.0,
        Check.NON_NEGATIVE: number >= 0.0,
        Check.FRACTION: 0.0 <= number < 1.0,
        Check.UNIT_INTERVAL: 0.0 <= number <= 1.0,
    }[check]
    if not ok:
        raise ConfigError(f"{where} is {given!r}; must be {check.value}")


_TABLE_COLUMNS = {
    "r_over_R": ("radius_fraction", None),
    "mass_per_length": ("mass_per_length", "mass_per_length"),
    "EI_flap": ("flap_bending_stiffness", "bending_stiffness"),
    "EI_lag": ("lag_bending_stiffness", "bending_stiffness"),
    "GJ": ("torsional_stiffness", "bending_stiffness"),
    "twist": ("twist", "angle"),
    "quarter_chord_aft_of_EA_over_R": ("quarter_chord_aft_of_elastic_axis", "radius_fraction"),
}


def _load_section_table(name: str, directory: Path, scale: float, source: str) -> SectionTable:
    """Read a station table whose header names each column and its unit: ``EI_flap [lb*ft^2]``.

    Mass and stiffnesses per length are multiplied by ``scale`` (blade.property_scale).
    """
    if name.startswith(EMBEDDED_PREFIX):
        path = Path(str(resources.files("sim") / "data")) / name[len(EMBEDDED_PREFIX) :]
    else:
        path = Path(name) if Path(name).is_absolute() else directory / name
    where = f"{source}: 'blade.section_table' ({path})"
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except OSError as error:
        raise ConfigError(f"{where}: cannot read: {error.strerror}") from None
    header, body = rows[0], [r for r in rows[1:] if r]
    columns: dict[str, np.ndarray] = {}
    for index, title in enumerate(header):
        label, _, unit = title.partition("[")
        label, unit = label.strip(), unit.rstrip("]").strip()
        if label not in _TABLE_COLUMNS:
            raise ConfigError(f"{where}: unknown column {label!r}; expected {', '.join(_TABLE_COLUMNS)}")
        target, kind = _TABLE_COLUMNS[label]
        try:
            raw = np.array([float(r[index]) for r in body])
        except (ValueError, IndexError):
            raise ConfigError(f"{where}: column {label!r} holds a value that is not a number") from None
        if not np.all(np.isfinite(raw)):
            raise ConfigError(f"{where}: column {label!r} holds a non-finite value")
        if kind in (None, "radius_fraction") or unit in ("", "-"):
            factor = 1.0
        elif kind == "angle":
            factor = angle_to_si(f"1 {unit}")
        else:
            factor = to_si(f"1 {unit}", kind)
        columns[target] = raw * factor
    missing = {t for t, _ in _TABLE_COLUMNS.values()} - set(columns)
    if missing:
        raise ConfigError(f"{where}: missing column(s) {', '.join(sorted(missing))}")
    fraction = columns["radius_fraction"]
    if np.any(np.diff(fraction) <= 0) or fraction[0] < 0 or fraction[-1] > 1.0 + 1e-12:
        raise ConfigError(f"{where}: r_over_R must increase strictly within [0, 1]")
    for target in ("mass_per_length", "flap_bending_stiffness", "lag_bending_stiffness", "torsional_stiffness"):
        if np.any(columns[target] <= 0):
            raise ConfigError(f"{where}: {target} must be positive at every station")
        columns[target] = columns[target] * scale
    return SectionTable(**columns)


def _blame(origin: dict, *keys: tuple[str, str]) -> str:
    """The file(s) that set ``keys`` (group, key), the user's own first: a consistency error names the file whose
    change caused it, not the baseline the other value came from."""
    sources = []
    for key in keys:
        source = origin[key][0]
        if source not in sources:
            sources.append(source)
    sources.sort(key=lambda s: s.startswith("<embedded"))
    return " and ".join(sources)


def _check_consistency(parameters: SystemParameters, origin: dict) -> None:
    rotor = parameters.rotor
    tip = rotor.rotational_speed * rotor.radius
    if abs(tip - rotor.tip_speed) > 0.005 * rotor.tip_speed:
        raise ConfigError(
            f"{_blame(origin, ('rotor', 'tip_speed'), ('rotor', 'radius'), ('rotor', 'rotational_speed'))}: "
            f"'rotor.tip_speed' {rotor.tip_speed:.4g} m/s disagrees with rotor.radius x rotor.rotational_speed = "
            f"{tip:.4g} m/s by more than 0.5 %: change them together"
        )
    if rotor.hub.value == "teetering" and rotor.blade_count != 2:
        raise ConfigError(
            f"{_blame(origin, ('rotor', 'blade_count'), ('rotor', 'hub'))}: a teetering hub (rotor.hub) needs "
            f"rotor.blade_count = 2, not {rotor.blade_count}; for more blades set rotor.hub = \"hingeless\""
        )
    if rotor.hub.value == "gimballed" and rotor.blade_count < 3:
        raise ConfigError(
            f"{_blame(origin, ('rotor', 'blade_count'), ('rotor', 'hub'))}: a gimballed hub (rotor.hub) needs "
            f"rotor.blade_count >= 3, not {rotor.blade_count}; for two blades set rotor.hub = \"teetering\""
        )
    rigid = parameters.rigid_blade
    table_keys = (("rigid_blade", "lag_table_collective_deg"), ("rigid_blade", "lag_table_frequency_per_rev"))
    if len(rigid.lag_table_collective_deg) != len(rigid.lag_table_frequency_per_rev):
        raise ConfigError(
            f"{_blame(origin, *table_keys)}: rigid_blade.lag_table_collective_deg and "
            "rigid_blade.lag_table_frequency_per_rev must have the same length"
        )
    if np.any(np.diff(rigid.lag_table_collective_deg) <= 0):
        raise ConfigError(f"{_blame(origin, table_keys[0])}: rigid_blade.lag_table_collective_deg must increase")
    if min(rigid.lag_table_frequency_per_rev) <= 0:
        raise ConfigError(f"{_blame(origin, table_keys[1])}: rigid_blade.lag_table_frequency_per_rev must be positive")
    if rigid.hinge_offset >= rotor.radius * rotor.root_cutout:
        raise ConfigError(
            f"{_blame(origin, ('rigid_blade', 'hinge_offset'), ('rotor', 'radius'), ('rotor', 'root_cutout'))}: "
            "rigid_blade.hinge_offset must lie inside the root cut-out (rotor.root_cutout x rotor.radius)"
        )
    elastic = parameters.elastic_blade
    first_station = float(parameters.blade.section_table.radius_fraction[0])
    if not first_station < elastic.pitch_bearing_radius_fraction <= rotor.root_cutout:
        raise ConfigError(
            f"{origin[('elastic_blade', 'pitch_bearing_radius_fraction')][0]}: "
            f"'elastic_blade.pitch_bearing_radius_fraction' is {elastic.pitch_bearing_radius_fraction!r}; the pitch "
            f"bearing must lie outboard of the blade root (the first section-table station, r/R = {first_station:.4g}) "
            f"and not outboard of the root cut-out (rotor.root_cutout = {rotor.root_cutout:.4g}), where the "
            "aerodynamic stations start pitched by the collective"
        )
    try:  # the elastic blade's section data: the mass-centre offset must fit the assumed chordwise inertia
        xv15_section_properties(parameters)
    except BeamModelError as error:
        key = ("blade", "mass_centre_forward_of_elastic_axis")
        raise ConfigError(
            f"{origin[key][0]}: 'blade.mass_centre_forward_of_elastic_axis' (with "
            f"'elastic_blade.mass_radius_of_gyration' from {origin[('elastic_blade', 'mass_radius_of_gyration')][0]}): "
            f"{error}") from None


def _portable_value(group: str, key: str, value, unit_system: str | None, directory: Path):
    """The value as it must appear in a merged, self-contained file (bare SI numbers get their SI unit)."""
    field_ = next(f for f in dataclasses.fields(_GROUPS[group]) if f.name == key)
    kind = field_.metadata["spec"].kind
    if unit_system == "SI" and kind is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
        return f"{float(value)!r} {SI_UNIT_NAMES[kind]}"
    if (group, key) == ("blade", "section_table") and isinstance(value, str):
        embedded = Path(str(resources.files("sim") / "data"))
        candidate = Path(value) if Path(value).is_absolute() else directory / value
        if value.startswith(EMBEDDED_PREFIX):
            return value
        if candidate.resolve().parent != embedded.resolve():
            return str(candidate.resolve())
        return EMBEDDED_PREFIX + candidate.name
    return value


def _dump_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_dump_value(v) for v in value) + "]"
    return repr(value)


def _dump_toml(name: str, merged: dict) -> str:
    lines = [f"name = {_dump_value(name)}", 'unit_system = "explicit"']
    for group in _GROUPS:
        lines.append("")
        lines.append(f"[{group}]")
        for key, value in merged.get(group, {}).items():
            lines.append(f"{key} = {_dump_value(value)}")
    return "\n".join(lines) + "\n"
