"""Reading the paper's printed tables from its text (shared by the analysis and the notebook tests)."""
import math
import re

from uav4pe_experiments import paths

REFERENCE = paths.reference_dir()      # None unless shared/reference is beside the workspace
PAPER = REFERENCE / 'uav4pe-paper.txt' if REFERENCE else None
STATS = ('count', 'mean', 'std', 'min', '25%', '50%', '75%', 'max')
TABLE4_COLUMNS = ('expNumber', 'targetFound', 'exploredArea', 'takeoffsCount', 'actionsTotal')


def paper_tokens_after(caption: str):
    """Whitespace tokens of the paper text after the last occurrence of a table caption."""
    text = PAPER.read_text(encoding='utf-8')
    return text[text.rindex(caption) + len(caption):].split()


def decimals(token: str) -> int:
    return len(token.split('.')[1]) if '.' in token else 0


def assert_as_printed(ours: float, token: str):
    """Equal to the paper's value to the number of decimals the paper printed."""
    if token == 'NaN':
        assert math.isnan(ours)
    else:
        assert abs(ours - float(token)) <= 0.5 * 10 ** -decimals(token) + 1e-9, (ours, token)


def paper_table4():
    """{(stat, column): printed token} of the paper's Table 4."""
    tokens = paper_tokens_after('Table 4. Experiments summary')
    start = next(i for i, t in enumerate(tokens) if t == 'count' and re.fullmatch(r'[\d.]+', tokens[i + 1]))
    table = {}
    for row, stat in enumerate(STATS):
        cells = tokens[start + 6 * row: start + 6 * row + 6]
        assert cells[0] == stat
        for column, token in zip(TABLE4_COLUMNS, cells[1:]):
            table[(stat, column)] = token
    return table
