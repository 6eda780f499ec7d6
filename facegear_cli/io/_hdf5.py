"""HDF5 helpers shared by the result writers."""

from __future__ import annotations

from datetime import datetime

import h5py


def software_attrs() -> dict[str, str]:
    """The root attributes every facegear file carries: ``software``, ``version`` and
    ``created`` (ISO 8601 with zone, DESIGN.md §5)."""
    from facegear_cli import __version__

    return {
        "software": "facegear",
        "version": __version__,
        "created": datetime.now().astimezone().isoformat(timespec="seconds"),
    }


def dimension_scale(h5, name: str, data, units: str, **attrs) -> h5py.Dataset:
    """Write the dataset ``name`` as a dimension scale with its ``units`` and any further
    attributes (``long_name``, ``description``); return it for ``dims[k].attach_scale``."""
    ds = h5.create_dataset(name, data=data)
    ds.attrs["units"] = units
    for key, value in attrs.items():
        ds.attrs[key] = value
    ds.make_scale(name.rsplit("/", 1)[-1])
    return ds
