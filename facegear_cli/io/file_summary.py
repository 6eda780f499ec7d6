"""What a facegear HDF5 file is, and the summary its root carries (``facegear info``).

Every file the commands write says what it holds by its datasets (DESIGN.md §5):

* ``sweep``: a sweep or a map (``status`` with ``parameter`` or ``parameter_x``);
* ``ehl``: one contact of ``facegear ehl -o`` (``pressure_pa``);
* ``mesh``: one LTCA of ``facegear mesh -o`` (``stiffness_n_per_m`` with ``pair_load_n``);
* ``tca``: a contact path of ``facegear tca -o`` (``pinion_angle_rad``).

The ``ehl``, ``mesh`` and ``tca`` files keep their command's ``--json`` summary as root
attributes (nested values of a mesh file as JSON text), next to the provenance (``software``,
``version``, ``created``, ``config_sha256``, ``config_yaml``). :func:`read_summary` gives them
back as plain values, so ``facegear info FILE --json`` repeats what the command printed when it
wrote the file. Both functions open the file directly: wrap them in
:func:`facegear_cli.io.files.read_checked` for files that may be damaged.
"""

from __future__ import annotations

import json
import os

import numpy as np

from facegear_cli.io.files import ResultFileError, open_result, reason

__all__ = ["SUMMARY_KINDS", "file_kind", "kind_of", "read_summary"]

#: The kinds whose root attributes are their summary (a sweep's is computed by its reader).
SUMMARY_KINDS = ("ehl", "mesh", "tca")
#: What wrote the file, and when: first in the summary (files before 2026-12-24 lack the first
#: three).
_PROVENANCE = ("software", "version", "created", "config_sha256")
#: Root attributes too long for a summary: the resolved configuration (its digest is kept).
_LEFT_OUT = ("config_yaml",)


def kind_of(f) -> str | None:
    """The kind of the open HDF5 file ``f`` (module docstring), None when it is none of them."""
    if "status" in f and ("parameter" in f or "parameter_x" in f):
        return "sweep"
    if "pressure_pa" in f:
        return "ehl"
    if "pair_load_n" in f and "stiffness_n_per_m" in f:
        return "mesh"
    return "tca" if "pinion_angle_rad" in f else None


def file_kind(path: str | os.PathLike) -> str | None:
    """:func:`kind_of` the file ``path``; :class:`ResultFileError` for a file that is missing,
    not HDF5 or damaged."""
    with open_result(path) as f:
        try:
            return kind_of(f)
        except Exception as exc:  # damaged metadata: h5py raises KeyError, RuntimeError, ...
            raise ResultFileError(f"{path}: corrupt HDF5 file ({reason(exc)})") from None


def read_summary(path: str | os.PathLike) -> dict:
    """``{kind, <root attributes>}`` of an ``ehl``, ``mesh`` or ``tca`` file, as plain values;
    ``{kind}`` alone for another file (a sweep's summary is computed from its datasets,
    :func:`facegear_cli.io.sweep_file.read_sweep`), so one read says which it is.

    Raises
    ------
    ResultFileError
        The file is missing, not HDF5 or damaged.
    """
    with open_result(path) as f:
        try:
            kind = kind_of(f)
            if kind not in SUMMARY_KINDS:
                return {"kind": kind}
            attrs = {k: _plain(v) for k, v in f.attrs.items() if k not in _LEFT_OUT}
        except Exception as exc:  # damaged metadata: h5py raises KeyError, RuntimeError, ...
            raise ResultFileError(f"{path}: corrupt HDF5 file ({reason(exc)})") from None
    first = {k: attrs.pop(k) for k in _PROVENANCE if k in attrs}
    return {"kind": kind, **first, **attrs}


def _plain(value):
    """An HDF5 attribute as a JSON-ready value: text decoded (JSON text parsed, ``"null"`` as
    None, how the mesh writer stores nested and missing values), arrays as lists."""
    if isinstance(value, bytes):
        value = value.decode("utf-8", errors="replace")
    if isinstance(value, str):
        if value == "null":
            return None
        if value[:1] in ("[", "{"):
            try:
                return json.loads(value)
            except ValueError:
                return value
        return value
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value
