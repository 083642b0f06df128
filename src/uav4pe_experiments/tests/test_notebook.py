"""The analysis notebook runs headless (nbclient, a real kernel) and prints the paper's Table 4 figures."""
import nbformat
import pytest

from uav4pe_experiments import analyze, cli, extract, notebook, paths
from paper_text import PAPER, STATS, TABLE4_COLUMNS, assert_as_printed, paper_table4

CSVS = paths.legacy_csvs()


def _printed_table4(executed):
    """{(stat, column): value} parsed from the notebook's printed Table 4."""
    text = notebook.cell_text(executed, 'table4')
    lines = text[text.index('Table 4'):].splitlines()[1:]
    assert lines[0].split() == list(TABLE4_COLUMNS)
    table = {}
    for line in lines[1:1 + len(STATS)]:
        stat, *values = line.split()
        for column, value in zip(TABLE4_COLUMNS, values):
            table[(stat, column)] = float(value)
    return table


@pytest.mark.skipif(len(CSVS) != 3, reason='the 2022 CSVs are not found')
def test_notebook_reproduces_table4_and_figure19_on_the_2022_data(tmp_path):
    out = tmp_path / 'executed.ipynb'
    assert cli.main(['notebook', '--out', str(out)]) == 0
    executed = nbformat.read(out, as_version=4)
    assert all(o.get('output_type') != 'error' for c in executed.cells for o in c.get('outputs', []))
    printed = _printed_table4(executed)
    ours = analyze.table4(analyze.load_results(CSVS))
    assert len(printed) == 40
    for (stat, column), value in printed.items():
        assert value == pytest.approx(round(ours.loc[stat, column], 2), abs=0.005)
    if PAPER is not None and PAPER.is_file():
        for key, token in paper_table4().items():
            assert_as_printed(printed[key], token)
    figure19 = notebook.cell_text(executed, 'figure19')
    # the means the 2022 notebook printed for its five folders (original-framework.md 6.6)
    table = analyze.cross_platform_by_type(analyze.load_results(CSVS))
    for conf, kind, mean in (('conf7.1', 'emulation', 50.2), ('conf7.1', 'real', 37.0),
                             ('conf7.1', 'simulation', 65.9), ('conf8', 'emulation', 35.0),
                             ('conf8', 'real', 42.0), ('conf8', 'simulation', 55.4)):
        assert round(table.loc[(conf, kind), 'mean'], 1) == mean
        assert f'{table.loc[(conf, kind), "mean"]:.2f}' in figure19


def test_notebook_runs_on_a_users_csv(tmp_path):
    rows = [extract.RunRecord('simulation', conf, 'Exp-1', map_name, i, 1, area, 2, 40 + i, [0, 1, 30, 8, 1],
                              [2] * (40 + i))
            for i, (conf, map_name, area) in enumerate([('conf0', 'map-16A', 100.0), ('conf7.1', 'map-16A', 100.0),
                                                        ('conf7.1', 'map-16B', 80.0), ('conf8', 'map-16A', 100.0),
                                                        ('conf7.2', 'map-16AD', 55.0)])]
    csv = tmp_path / 'mine.csv'
    extract.write_csv(rows, csv)
    executed = notebook.run_notebook([csv])
    printed = _printed_table4(executed)
    assert printed[('count', 'actionsTotal')] == 5 and printed[('max', 'actionsTotal')] == 44
    assert 'conf7.1' in notebook.cell_text(executed, 'figure19')


def test_notebook_names_a_missing_csv(tmp_path, capsys):
    assert cli.main(['notebook', str(tmp_path / 'nope.csv'), '--out', str(tmp_path / 'x.ipynb')]) == 2
    assert 'nope.csv: no such results CSV' in capsys.readouterr().err
    assert not (tmp_path / 'x.ipynb').exists()
