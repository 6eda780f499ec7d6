"""Files at the edges: sweep results, contact paths, EHL fields, users' mesh tables.

Modules
-------
sweep_file : sweep result HDF5: streaming writer (SWMR), resume, reader, xarray view, shard merge
tca_file   : contact path of ``facegear tca -o``
_hdf5      : dimension scales with their units, shared by the writers
ehl_file   : pressure and film fields of ``facegear ehl -o``
mesh_table : a user's mesh stiffness and friction table (CSV or HDF5) for ``mesh.source: file``
mesh_file  : the LTCA of ``facegear mesh -o`` (a ``mesh.source: file`` table plus diagnostics)
file_summary : which kind of facegear file an HDF5 file is, and the summary its root carries
               (``facegear info`` of tca, ehl and mesh files)
"""

from facegear_cli.io.sweep_file import merge_sweeps, open_sweep, read_sweep

__all__ = ["open_sweep", "read_sweep", "merge_sweeps"]
