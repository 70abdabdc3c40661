"""Scenario files (TOML) → validated :class:`~lbcl_mj.scenario.schema.Scenario`.

Validation is strict: an unknown section or key, a value of the wrong type, or an impossible
value raises :class:`ScenarioError` naming the file and the dotted key. After the types, the
scenario is fitted to its model (``fit.py``: joint counts, ranges, the physics step).
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
import re
import tomllib
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lbcl_mj import shipped
from lbcl_mj.control.observer import settling_time
from lbcl_mj.errors import ConfigError, ScenarioError, one_line
from lbcl_mj.laws.family import law_names
from lbcl_mj.scenario.fit import fit_to_model
from lbcl_mj.scenario.schema import NOT_FROM_TOML, RENAMED, Scenario

MODEL_SUFFIXES = (".xml", ".mjcf", ".urdf")


def load_scenario(path: str | Path, changes: Mapping[str, Any] | None = None) -> Scenario:
    """Read and validate a scenario TOML file — a path, or a shipped scenario's name
    (``arm/circular``; ``shipped.scenario_path``); ``changes`` ({"section.key": value})
    replace or add values before validation, as if the file said so (a study's variants of a
    file, ``--set``), and are kept in ``Scenario.changes``."""
    path = shipped.scenario_path(path)
    name = shipped.display(path)
    if not path.is_file():
        names = shipped.scenario_names()
        hint = did_you_mean(str(shipped.short_name(path)), names)
        raise ScenarioError(
            name,
            None,
            f"scenario file not found (here, nor among the shipped ones in "
            f"{shipped.scenarios()}){hint}",
        )
    try:
        text = path.read_bytes()
    except OSError as exc:  # permissions, a folder, a loop: one line naming the file
        raise ScenarioError(name, None, f"cannot read it: {exc.strerror or exc}") from None
    if path.suffix.lower() in MODEL_SUFFIXES or text.lstrip()[:1] == b"<":
        raise ScenarioError(
            name,
            None,
            "this is a model (MJCF/XML), not a scenario: expected a scenario .toml, which names "
            "its model in plant.model (e.g. scenarios/arm/circular.toml)",
        )
    try:
        raw = tomllib.loads(text.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError(name, None, f"not valid TOML: {one_line(exc)}") from None
    for key, value in (changes or {}).items():
        _set_dotted(raw, key, value)
    _refuse_renamed(raw, name)
    sc = _build(Scenario, raw, name, "")
    frozen = tuple((k, _frozen(v)) for k, v in (changes or {}).items())
    sc = dataclasses.replace(sc, source=name, base_dir=str(path.parent), changes=frozen)
    _check_consistency(sc, name)
    return _label_diagnostics(_resolve_t_delta(fit_to_model(sc, name), name))


def scenario_from_dict(data: Mapping[str, Any], base_dir: str = ".") -> Scenario:
    """A scenario as ``Scenario.to_dict`` wrote it (a ``results.json``), typed and checked key
    by key again but not refitted to its model (the run that wrote it did that)."""

    def known(d: Mapping[str, Any]) -> dict[str, Any]:  # None: the field's default (None)
        return {k: known(v) if isinstance(v, dict) else v for k, v in d.items() if v is not None}

    raw = known({k: v for k, v in data.items() if k not in NOT_FROM_TOML})
    source = str(data.get("source", "<results.json>"))
    sc = _build(Scenario, raw, source, "")
    changes = tuple((k, _frozen(v)) for k, v in (data.get("changes") or {}).items())
    notes = tuple(data.get("notes") or ())
    return dataclasses.replace(sc, source=source, base_dir=base_dir, notes=notes, changes=changes)


def _frozen(value: Any) -> Any:
    """A change's value, hashable (lists as tuples; ``_set_dotted`` turns them back)."""
    return tuple(_frozen(v) for v in value) if isinstance(value, list | tuple) else value


def _refuse_renamed(raw: dict[str, Any], path: str) -> None:
    """A key of an earlier version of the schema: one line with its new name."""
    for old, new in RENAMED.items():
        section, name = old.split(".")
        if isinstance(raw.get(section), dict) and name in raw[section]:
            raise ScenarioError(path, old, f"was renamed: write it as {new}")
    for section in sorted({old.split(".")[0] for old in RENAMED}):
        if section in raw:
            table = raw[section] if isinstance(raw[section], dict) else {}
            key = f"{section}.{next(iter(table))}" if table else section
            successor = RENAMED[next(o for o in RENAMED if o.startswith(section + "."))]
            new = successor.split(".")[0]
            news = ", ".join(n for o, n in RENAMED.items() if o.startswith(section + "."))
            raise ScenarioError(
                path,
                key,
                f"there is no section [{section}] — did you mean [{new}]? (an old [{section}] "
                f"section's keys are now {news}); [{new}] takes "
                f"{', '.join(sorted(_section_keys(new)))}",
            )


def _label_diagnostics(sc: Scenario) -> Scenario:
    """Settings that are diagnostics, not the method, say so in the scenario's notes."""
    notes = []
    if sc.stack.evaluate_at == "current_state":
        notes.append(
            "DIAGNOSTIC: stack.evaluate_at = 'current_state' evaluates every stack point at "
            "the current state (the bug of the authors' group's later code), not the paper's "
            "law"
        )
    if sc.stack.acceleration == "exact":
        notes.append(
            "DIAGNOSTIC (an oracle): stack.acceleration = 'exact' gives the history stack "
            "MuJoCo's true q̈ instead of the observer's estimate — never a headline"
        )
    return dataclasses.replace(sc, notes=(*sc.notes, *notes)) if notes else sc


def _set_dotted(raw: dict[str, Any], key: str, value: Any) -> None:
    *sections, name = key.split(".")
    for sec in sections:
        raw = raw.setdefault(sec, {})
        if not isinstance(raw, dict):
            raise ScenarioError("--set", key, f"{sec!r} is a value, not a section")
    if isinstance(value, dict) and isinstance(raw.get(name), dict):
        for k, v in value.items():  # a table merges into the section the file has
            _set_dotted(raw[name], k, v)
        return
    raw[name] = _thawed(value)


def _thawed(value: Any) -> Any:
    return [_thawed(v) for v in value] if isinstance(value, list | tuple) else value


def _resolve_t_delta(sc: Scenario, path: str) -> Scenario:
    """stack.t_delta_from = "lemma": t_Δ from Lemma ObserverLemma (observer.settling_time)."""
    if sc.stack.t_delta_from != "lemma":
        return sc
    o, g = sc.observer, sc.gains
    if not o.accuracy > 0:
        raise ScenarioError(path, "observer.accuracy", "must be > 0 when t_delta_from = 'lemma'")
    try:
        t = settling_time(g.k_delta, g.alpha2, o.delta_f, o.accuracy, o.z0_norm)
    except ConfigError as exc:
        raise ScenarioError(path, "observer.accuracy", str(exc)) from None
    return dataclasses.replace(sc, stack=dataclasses.replace(sc.stack, t_delta=t))


def _section_keys(section: str) -> list[str]:
    """The keys a scenario section takes (the schema's field names)."""
    hint = typing.get_type_hints(Scenario).get(section)
    return [f.name for f in dataclasses.fields(hint)] if dataclasses.is_dataclass(hint) else []


def did_you_mean(word: str, options) -> str:
    """ " — did you mean 'x'?" for the option nearest ``word`` (difflib), or ""."""
    close = difflib.get_close_matches(str(word), [str(o) for o in options], n=1, cutoff=0.6)
    return f" — did you mean {close[0]!r}?" if close else ""


def _build(cls: type, raw: dict[str, Any], path: str, prefix: str) -> Any:
    """Instantiate dataclass ``cls`` from a TOML table, validating every key."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in NOT_FROM_TOML}
    unknown = sorted(set(raw) - set(fields))
    if unknown:
        hint = did_you_mean(unknown[0], fields)
        raise ScenarioError(
            path, prefix + unknown[0], f"unknown key{hint}; expected one of {sorted(fields)}"
        )
    values = {}
    for name, value in raw.items():
        key, hint = prefix + name, hints[name]
        if dataclasses.is_dataclass(hint):
            if not isinstance(value, dict):
                raise ScenarioError(path, key, f"expected a table [{key}], got {value!r}")
            values[name] = _build(hint, value, path, key + ".")
        else:
            values[name] = _check_value(value, hint, fields[name].metadata, path, key)
    return cls(**values)


def _check_value(value: Any, hint: Any, rules: Any, path: str, key: str) -> Any:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):  # X | None, float | list
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        listed = next((a for a in options if typing.get_origin(a) is list), None)
        chosen = listed if isinstance(value, list) and listed else options[0]
        return _check_value(value, chosen, rules, path, key)
    if typing.get_origin(hint) is list:
        (item_t,) = typing.get_args(hint)
        if not isinstance(value, list):
            raise ScenarioError(path, key, f"expected a list, got {value!r}")
        items = [_check_item(v, item_t, path, key) for v in value]
        flat = [x for v in items for x in (v if isinstance(v, list) else [v])]
        if "item_ge" in rules and any(v < rules["item_ge"] for v in flat):
            raise ScenarioError(path, key, f"every value must be ≥ {rules['item_ge']}")
        if "length" in rules and len(items) != rules["length"]:
            raise ScenarioError(path, key, f"expected {rules['length']} values, got {len(items)}")
        return items
    value = _check_scalar(value, hint, path, key)
    if "gt" in rules and not value > rules["gt"]:
        raise ScenarioError(path, key, f"must be > {rules['gt']}, got {value!r}")
    if "ge" in rules and not value >= rules["ge"]:
        raise ScenarioError(path, key, f"must be ≥ {rules['ge']}, got {value!r}")
    if "choices" in rules:
        choices = rules["choices"]() if callable(rules["choices"]) else rules["choices"]
        if value not in choices:
            hint = did_you_mean(value, choices) if isinstance(value, str) else ""
            raise ScenarioError(path, key, f"expected one of {list(choices)}, got {value!r}{hint}")
    return value


def _check_item(value: Any, item_t: Any, path: str, key: str) -> Any:
    """One list item; ``float | list[float]`` accepts a number or a list of numbers."""
    if typing.get_args(item_t):  # the Sines union
        if isinstance(value, list):
            return [_check_scalar(v, float, path, key) for v in value]
        return _check_scalar(value, float, path, key)
    return _check_scalar(value, item_t, path, key)


def _check_scalar(value: Any, t: type, path: str, key: str) -> Any:
    ok = {
        float: isinstance(value, int | float) and not isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        bool: isinstance(value, bool),
        str: isinstance(value, str),
    }[t]
    if not ok:
        raise ScenarioError(path, key, f"expected {t.__name__}, got {value!r}")
    if t is float:
        value = float(value)
        if not math.isfinite(value):
            raise ScenarioError(path, key, f"must be finite, got {value!r}")
    return value


NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")  # a file-name-safe word, ≤ 100 chars


def _check_events(sc: Scenario, path: str) -> None:
    """The events' times inside the run, a disturbance's profile complete."""
    ev, T, dt = sc.events, sc.sim.duration, sc.sim.control_dt
    last = T - dt  # [s] the last control step: an event after it would never happen
    if ev.payload_mass > 0 and not ev.payload_time <= last + 1e-12:
        raise ScenarioError(
            path,
            "events.payload_time",
            f"{ev.payload_time:g} s is after the run's last control step ({last:g} s of "
            f"{T:g} s): the payload would never be added",
        )
    if ev.disturbance == "none":
        if ev.disturbance_torque is not None:
            raise ScenarioError(
                path,
                "events.disturbance_torque",
                'does nothing with events.disturbance = "none": choose "step" or "sine", or '
                "drop the amplitude",
            )
        return
    nyquist = 0.5 / dt  # [Hz]
    if ev.disturbance == "sine" and not ev.disturbance_hz < nyquist:
        raise ScenarioError(
            path,
            "events.disturbance_hz",
            f"{ev.disturbance_hz:g} Hz is not below the control rate's Nyquist frequency "
            f"({nyquist:g} Hz): the torque, held for each control step, would alias or vanish",
        )
    if ev.disturbance_torque is None:
        raise ScenarioError(
            path,
            "events.disturbance_torque",
            f"disturbance = {ev.disturbance!r} needs its amplitude, one value per joint [N m]",
        )
    if not ev.disturbance_start <= last + 1e-12:
        raise ScenarioError(
            path,
            "events.disturbance_start",
            f"{ev.disturbance_start:g} s is after the run's last control step ({last:g} s of "
            f"{T:g} s): the disturbance would never act",
        )
    stop = ev.disturbance_stop
    if stop is not None and not stop > ev.disturbance_start:
        raise ScenarioError(
            path, "events.disturbance_stop", "must be later than events.disturbance_start"
        )


def _check_tuned(sc: Scenario, path: str) -> None:
    """[tuned] as ``lbcl-mj tune --write`` writes it: one positive scale per registered law."""
    tu = sc.tuned
    if len(tu.scale) != len(tu.laws):
        raise ScenarioError(
            path,
            "tuned.scale",
            f"expected one scale per law of tuned.laws ({len(tu.laws)}), got {len(tu.scale)}",
        )
    unknown = [law for law in tu.laws if law not in law_names()]
    if unknown:
        raise ScenarioError(
            path, "tuned.laws", f"unknown law {unknown[0]!r}; expected some of {law_names()}"
        )
    if any(not v > 0 for v in tu.scale):
        raise ScenarioError(path, "tuned.scale", f"every scale must be > 0, got {tu.scale}")


def _check_consistency(sc: Scenario, path: str) -> None:
    """The name (it becomes part of output paths), and rules that tie two keys together."""
    if not NAME.fullmatch(sc.name) or ".." in sc.name:
        raise ScenarioError(
            path,
            "name",
            f"{sc.name!r} is not a name: use letters, digits, "
            "'_', '-' and '.', starting with a letter or digit, "
            "no '..', at most 100 characters",
        )
    g = sc.gains
    if not g.Gamma_lambda_min < g.Gamma0 < g.Gamma_lambda_max:
        raise ScenarioError(
            path, "gains.Gamma0", "must lie strictly between Gamma_lambda_min and Gamma_lambda_max"
        )
    sense = sc.sensing
    if sense.cutoff_hz > 0 and not sense.filter_order:  # a setting that would do nothing
        raise ScenarioError(
            path,
            "sensing.cutoff_hz",
            f"{sense.cutoff_hz:g} Hz does nothing with sensing.filter_order = 0 (no filter): "
            "set a filter order of 1 or 2, or drop the cut-off",
        )
    if sense.velocity_noise > 0 and sense.velocity == "difference":
        raise ScenarioError(
            path,
            "sensing.velocity_noise",
            'does nothing with sensing.velocity = "difference" (q̇ is then differenced from the '
            'measured q): give sensing.position_noise instead, or measure q̇ ("exact")',
        )
    if sense.filter_order and not 0 < sense.cutoff_hz < 0.5 / sc.sim.control_dt:
        raise ScenarioError(
            path,
            "sensing.cutoff_hz",
            f"must lie in (0, {0.5 / sc.sim.control_dt:g}) Hz "
            "(above 0, below the control rate's Nyquist frequency) with "
            "sensing.filter_order > 0",
        )
    if sense.delay * sc.sim.control_dt >= sc.sim.duration:
        raise ScenarioError(
            path,
            "sensing.delay",
            f"{sense.delay} control steps is not shorter than the run ({sc.sim.duration:g} s)",
        )
    if sc.actuation.delay * sc.sim.control_dt >= sc.sim.duration:
        raise ScenarioError(
            path,
            "actuation.delay",
            f"{sc.actuation.delay} control steps is not "
            f"shorter than the run ({sc.sim.duration:g} s)",
        )
    _check_events(sc, path)
    _check_tuned(sc, path)

    edges = sc.metrics.band_edges
    if not edges or any(b <= a for a, b in itertools.pairwise(edges)):
        raise ScenarioError(
            path,
            "metrics.band_edges",
            f"expected increasing numbers ≥ 0, at least one (half-widths of Ω), got {edges}",
        )
    if not sc.initial.theta_low <= sc.initial.theta_high:
        raise ScenarioError(path, "initial.theta_high", "must be ≥ initial.theta_low")
    ref = sc.reference
    counts = {
        len(v) if isinstance(v, list) else 1
        for f in (ref.amplitude, ref.omega, ref.phase)
        for v in f
    }
    if len(counts - {1}) > 1:
        raise ScenarioError(
            path, "reference.amplitude", "every joint needs the same number of sine components"
        )
    if not sc.model_path().is_file():
        raise ScenarioError(path, "plant.model", f"model file not found: {sc.model_path()}")
