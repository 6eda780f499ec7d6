"""``facegear info`` of the files of ``facegear tca``, ``ehl`` and ``mesh -o``; their provenance.

Kind 4 (contracts, DESIGN.md §4-5): every file a command writes carries ``software``,
``version`` and ``created`` (ISO 8601 with zone) as a sweep does, and its command's ``--json``
summary; ``facegear info FILE --json`` gives that summary back, key for key and value for value,
with the file's ``kind`` and provenance; what ``info`` and ``plot`` cannot do with such a file
is one line and exit 2.
"""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import h5py
import pytest

from facegear_cli import __version__
from facegear_cli.cli import main

from .test_mesh_command import SMALL

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
COMMANDS = {
    "tca": ["tca", CONFIGS / "paper_table1.yaml"],
    "ehl": ["ehl", CONFIGS / "contact.yaml", "--set", "numerics.grid=33"],
    "mesh": ["mesh", CONFIGS / "paper_table1.yaml", *SMALL, "--set", "mesh.phase_points=16"],
}


def _run(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """Each command run once with ``-o`` and ``--json``: {kind: (file, printed summary)}."""
    root = tmp_path_factory.mktemp("files")
    out = {}
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FACEGEAR_CACHE", str(root / "cache"))
        for kind, args in COMMANDS.items():
            path = root / f"{kind}.h5"
            code = main([str(a) for a in (*args, "-o", path, "--json")])
            assert code == 0, kind
            out[kind] = path
    return out


@pytest.mark.parametrize("kind", list(COMMANDS))
def test_every_file_says_what_wrote_it_and_when(written, kind):
    with h5py.File(written[kind]) as f:
        assert f.attrs["software"] == "facegear"
        assert f.attrs["version"] == __version__
        created = datetime.fromisoformat(f.attrs["created"])
        assert created.tzinfo is not None
        assert "config_yaml" in f.attrs and len(f.attrs["config_sha256"]) == 64


@pytest.mark.parametrize("kind", list(COMMANDS))
def test_info_gives_back_the_commands_summary(written, kind, capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("FACEGEAR_CACHE", str(written["mesh"].parent / "cache"))
    path = written[kind]
    # the command again, to the same summary (runtime and cache state aside)
    code, printed, err = _run(capsys, *COMMANDS[kind], "-o", tmp_path / "again.h5", "--json")
    assert code == 0, err
    printed = json.loads(printed)
    code, out, err = _run(capsys, "info", path, "--json")
    assert code == 0, err
    stored = json.loads(out)  # one JSON object, nothing else on stdout
    assert stored["file"] == str(path) and stored["kind"] == kind
    assert stored["software"] == "facegear" and stored["version"] == __version__
    assert "config_yaml" not in stored
    for key, value in printed.items():
        if key not in ("runtime_s", "cache"):
            assert stored[key] == value, key
    code, out, err = _run(capsys, "info", path)
    assert code == 0, err
    assert f"{kind} file" in out and "config_sha256" in out


def test_what_info_and_plot_cannot_do_is_one_line(written, capsys, tmp_path):
    code, out, err = _run(capsys, "info", written["tca"], "--compare", written["mesh"])
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--compare" in err and "tca file" in err
    code, out, err = _run(capsys, "plot", written["tca"], "-o", tmp_path / "tca.png")
    assert code == 2 and err.count("\n") == 1 and "facegear tca -o" in err
    assert not (tmp_path / "tca.png").exists()
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = [1.0]
    code, out, err = _run(capsys, "info", other, "--json")
    assert code == 2 and out == "" and err.count("\n") == 1 and str(other) in err
