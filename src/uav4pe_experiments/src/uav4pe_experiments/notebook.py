"""The analysis notebook shipped with the package (``notebooks/uav4pe_analysis.ipynb``), executed headless.

    uav4pe-experiments notebook [CSV ...] --out executed.ipynb

runs every cell in a fresh Jupyter kernel (nbclient, the workspace's Python) on the given results CSVs (default:
the 2022 CSVs) and writes the notebook with its outputs. A failing cell is one clear error naming the cell.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Optional, Sequence

from uav4pe_experiments.errors import InputError

NOTEBOOK = 'notebooks/uav4pe_analysis.ipynb'
CSV_ENV = 'UAV4PE_RESULTS_CSV'


class NotebookError(InputError):
    """The notebook could not be run (the message names the cell and the error)."""


def notebook_path() -> Path:
    from uav4pe_environments import resources
    return resources.find('uav4pe_experiments', NOTEBOOK)


def run_notebook(csvs: Sequence[os.PathLike], out: Optional[os.PathLike] = None, timeout_s: float = 600.0):
    """Execute the notebook on ``csvs`` (none: the 2022 CSVs); returns the executed notebook (and writes it to
    ``out`` atomically when given)."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError

    from uav4pe_experiments.files import write_text
    for csv in csvs:
        if not Path(csv).is_file():
            raise NotebookError(f'{csv}: no such results CSV')
    notebook = nbformat.read(notebook_path(), as_version=4)
    previous = os.environ.get(CSV_ENV)
    os.environ[CSV_ENV] = os.pathsep.join(str(Path(csv).resolve()) for csv in csvs)
    try:  # the kernel inherits this process's environment, and so the CSV list
        NotebookClient(notebook, timeout=timeout_s, kernel_name='python3',
                       resources={'metadata': {'path': os.getcwd()}}).execute()
    except CellExecutionError as exc:
        for number, cell in enumerate(notebook.cells, start=1):
            if any(o.get('output_type') == 'error' for o in cell.get('outputs', [])):
                first_line = cell.source.strip().splitlines()[0] if cell.source.strip() else ''
                raise NotebookError(f'{notebook_path()}: cell {number} ({first_line!r}) failed: '
                                    f'{exc.ename}: {exc.evalue}')
        raise NotebookError(f'{notebook_path()}: a cell failed: {exc.ename}: {exc.evalue}')
    finally:
        if previous is None:
            os.environ.pop(CSV_ENV, None)
        else:
            os.environ[CSV_ENV] = previous
    if out is not None:
        write_text(out, nbformat.writes(notebook))
    return notebook


def cell_text(notebook, tag: str) -> str:
    """The printed output (stdout) of the cell tagged ``tag``."""
    for cell in notebook.cells:
        if tag in cell.get('metadata', {}).get('tags', []):
            return ''.join(o.get('text', '') for o in cell.get('outputs', [])
                           if o.get('output_type') == 'stream' and o.get('name') == 'stdout')
    raise KeyError(f'no cell tagged {tag!r} in the notebook')
