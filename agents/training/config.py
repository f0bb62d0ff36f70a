"""A training config: rl-baselines3-zoo's YAML, with inheritance, parsed and checked in full.

A config file holds one mapping under ``BipedSlope-v0`` in the zoo's format (``n_envs``,
``n_timesteps``, ``policy``, ``normalize``, ``env_kwargs``, ``env_wrapper``, ``callback``,
``policy_kwargs`` and the algorithm's hyperparameters). A config that differs from another says
so: ``base: other.yml`` (a path beside it) inherits that file's mapping, and the file gives
only what it changes. Mappings merge key by key (``env_kwargs``, ``reward_weights``), ``null``
removes the base's value (its default applies), and any other value replaces it. ``resolve``
returns the merged mapping, which ``train.py`` records in full in the run's ``config.yml``.

Beyond the zoo's keys, what ``train.py`` needs to reproduce a run from the config alone:

- ``action_offset``: a contender's gains file (``constant:`` or ``schedule:``) the policy acts
  as a residual around; saved beside the model, and applied wherever the model is walked;
- ``learning_wrapper``: wrappers, by import path, around every env the learner steps
  (training and evaluation alike), after the offset: reward shaping that the benchmark never
  sees (the benchmark scores success). ``env_wrapper`` wraps the training envs only: it is
  where their episodes come from;
- ``init_from``: a run folder to start from (its best model and observation statistics);
- ``eval_sets``, ``eval_episodes``, ``eval_skip``, ``eval_freq``, ``checkpoint_freq``: model
  selection (``eval_skip``: a file of selection episodes not to walk, ``training.selection``).

Wrappers and callbacks are named by import path, in the zoo's three forms: ``module.Class``,
``{module.Class: {arg: value}}``, or a list of these. Each is imported and its arguments bound
at load time, so a bad name is a one-line ``ValueError`` before anything runs.
"""

from __future__ import annotations

import copy
import importlib
import inspect
import math
import pathlib

import yaml

from biped_slope_env.fileio import yaml_error_text

__all__ = ["ENV_ID", "load_config", "resolve", "DEFAULT_CONFIG", "CONFIG_DIR", "named_objects",
           "build"]

ENV_ID = "BipedSlope-v0"
CONFIG_DIR = pathlib.Path(__file__).resolve().parent.parent / "configs"
DEFAULT_CONFIG = CONFIG_DIR / "ppo.yml"
# keys that are not the algorithm's own arguments
RUN_KEYS = ("n_envs", "n_timesteps", "normalize", "env_kwargs", "policy", "env_wrapper",
            "callback", "learning_wrapper", "action_offset", "init_from", "eval_sets",
            "eval_episodes", "eval_skip", "eval_freq", "checkpoint_freq", "algo")
ALGOS = ("ppo", "sac", "tqc")
MAX_BASES = 10


def _read(path: pathlib.Path) -> dict:
    try:
        raw = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such config file") from None
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML: {yaml_error_text(e)}") from None
    if not isinstance(raw, dict) or not isinstance(raw.get(ENV_ID), dict):
        raise ValueError(f"{path}: expected a top-level mapping {ENV_ID!r} (rl-zoo format)")
    unknown = sorted(set(raw) - {ENV_ID, "base"})
    if unknown:
        raise ValueError(f"{path}: unknown top-level key(s) {', '.join(unknown)} (allowed: base, "
                         f"{ENV_ID})")
    return raw


def _merge(base: dict, child: dict) -> dict:
    """``child`` over ``base``: mappings merge key by key, ``null`` removes the base's value,
    anything else replaces it."""
    out = copy.deepcopy(base)
    for k, v in child.items():
        if v is None:
            out.pop(k, None)
        elif isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def resolve(path: str | pathlib.Path) -> tuple[dict, list[str]]:
    """The config's mapping with its ``base`` chain merged in, and the chain (this file first)."""
    path = pathlib.Path(path)
    chain, mappings = [], []
    while True:
        raw = _read(path)
        if str(path) in chain:
            raise ValueError(f"{chain[0]}: its base chain returns to {path}")
        chain.append(str(path))
        mappings.append(raw[ENV_ID])
        if raw.get("base") is None:
            break
        if len(chain) > MAX_BASES:
            raise ValueError(f"{chain[0]}: a base chain longer than {MAX_BASES}")
        if not isinstance(raw["base"], str):
            raise ValueError(f"{path}: base must be a file name, got {raw['base']!r}")
        path = path.parent / raw["base"]
    merged: dict = {}
    for m in reversed(mappings):
        merged = _merge(merged, m)
    return merged, chain


def named_objects(spec, where: str, key: str) -> list[list]:
    """A zoo-style list of ``[module.Class, kwargs]`` (``env_wrapper``, ``callback``), each
    checked to import and to take its arguments."""
    if spec is None:
        return []
    out = []
    for item in spec if isinstance(spec, list) else [spec]:
        if isinstance(item, dict) and len(item) == 1:
            (name, kwargs), = item.items()
            kwargs = {} if kwargs is None else kwargs
        else:
            name, kwargs = item, {}
        if not isinstance(name, str) or "." not in name or not isinstance(kwargs, dict):
            raise ValueError(f"{where}: {key} must be 'module.Class', "
                             f"{{'module.Class': {{arg: value}}}} or a list of these, "
                             f"got {item!r}")
        obj = _import(name, where, key)
        try:
            inspect.signature(obj).bind(*([None] if key != "callback" else []), **kwargs)
        except TypeError as e:
            raise ValueError(f"{where}: {key} {name!r}: {e}") from None
        out.append([name, dict(kwargs)])
    return out


def _import(name: str, where: str, key: str):
    module, _, attr = name.rpartition(".")
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError):
        raise ValueError(f"{where}: {key} {name!r} does not import") from None


def build(pairs: list[list], *first):
    """Instantiate ``named_objects``' pairs in order: ``cls(*first, **kwargs)`` each (a
    wrapper's ``first`` is the env it wraps, and each wraps the one before)."""
    out = first[0] if first else None
    for name, kwargs in pairs:
        cls = _import(name, "config", "object")
        out = cls(out, **kwargs) if first else cls(**kwargs)
    return out


def _eval_dict(text: str, key: str) -> dict:
    try:
        value = eval(text, {"__builtins__": {}}, {"dict": dict})  # the zoo's own convention
    except Exception as e:  # noqa: BLE001
        raise ValueError(f"{key}: cannot parse {text!r}: {e}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{key} must be a dict(...) expression, got {text!r}")
    return value


def _positive_int(value, where: str, key: str) -> int | None:
    if value is None:
        return None
    try:
        n = int(float(value))
    except (TypeError, ValueError):
        n = 0
    if n < 1 or n != float(value):
        raise ValueError(f"{where}: {key} must be a positive integer, got {value!r}")
    return n


def load_config(path: str | pathlib.Path = DEFAULT_CONFIG) -> dict:
    """The config, parsed: ``hyperparams`` (the algorithm's arguments), ``algo``, ``policy``,
    ``env_kwargs``, ``n_envs``, ``n_timesteps``, ``normalize`` (VecNormalize kwargs or None),
    ``env_wrapper``, ``learning_wrapper``, ``callback`` (lists of ``[module.Class, kwargs]``),
    ``action_offset``, ``init_from``, ``eval_*``, ``checkpoint_freq``; ``resolved`` (the merged
    mapping) and ``chain`` (the files it came from)."""
    where = str(path)
    hp, chain = resolve(path)
    resolved = copy.deepcopy(hp)
    algo = str(hp.get("algo", "ppo")).lower()
    if algo not in ALGOS:
        raise ValueError(f"{where}: algo must be one of {', '.join(ALGOS)}, got {algo!r}")
    eval_sets = hp.get("eval_sets", ["val"])
    if isinstance(eval_sets, str):
        eval_sets = [eval_sets]
    if not (isinstance(eval_sets, list) and eval_sets and all(isinstance(s, str)
                                                              for s in eval_sets)):
        raise ValueError(f"{where}: eval_sets must be a list of suite names, got {eval_sets!r}")
    cfg = {
        "algo": algo,
        "n_envs": _positive_int(hp.get("n_envs", 1), where, "n_envs"),
        "n_timesteps": _positive_int(hp.get("n_timesteps", 1e5), where, "n_timesteps"),
        "policy": hp.get("policy", "MlpPolicy"),
        "env_kwargs": dict(hp.get("env_kwargs") or {}),
        "normalize": None,
        "env_wrapper": named_objects(hp.get("env_wrapper"), where, "env_wrapper"),
        "learning_wrapper": named_objects(hp.get("learning_wrapper"), where, "learning_wrapper"),
        "callback": named_objects(hp.get("callback"), where, "callback"),
        "action_offset": hp.get("action_offset"),
        "init_from": hp.get("init_from"),
        "eval_sets": list(eval_sets),
        "eval_episodes": _positive_int(hp.get("eval_episodes"), where, "eval_episodes"),
        "eval_skip": hp.get("eval_skip"),
        "eval_freq": _positive_int(hp.get("eval_freq", 10_000), where, "eval_freq"),
        "checkpoint_freq": _positive_int(hp.get("checkpoint_freq", 20_000), where,
                                         "checkpoint_freq"),
        "resolved": resolved,
        "chain": chain,
    }
    for key in ("action_offset", "init_from", "eval_skip"):
        if cfg[key] is not None and not isinstance(cfg[key], str):
            raise ValueError(f"{where}: {key} must be a path, got {cfg[key]!r}")
    norm = hp.get("normalize", False)
    if isinstance(norm, str):
        cfg["normalize"] = _eval_dict(norm, "normalize")
    elif norm:
        cfg["normalize"] = {}
    if cfg["normalize"] is not None:
        cfg["normalize"].setdefault("gamma", hp.get("gamma", 0.99))
    hyper = {k: v for k, v in hp.items() if k not in RUN_KEYS}
    if isinstance(hyper.get("policy_kwargs"), str):
        hyper["policy_kwargs"] = _eval_dict(hyper["policy_kwargs"], "policy_kwargs")
    for k in ("learning_rate", "clip_range", "gamma", "gae_lambda", "ent_coef", "vf_coef", "tau",
              "target_entropy"):
        if k in hyper and isinstance(hyper[k], (int, float, str)) and not (
                k in ("ent_coef", "target_entropy") and str(hyper[k]).startswith("auto")):
            hyper[k] = float(hyper[k])
            if not math.isfinite(hyper[k]):
                raise ValueError(f"{where}: {k} must be finite")
    from .model import check_hyperparams

    check_hyperparams(where, algo, cfg["policy"], hyper)
    cfg["hyperparams"] = hyper
    cfg["env_kwargs"] = {k: tuple(v) if isinstance(v, list) else v
                         for k, v in cfg["env_kwargs"].items()}
    return cfg
