"""The notebooks run top to bottom on their quick setting (they only call the library), and each computes what
it says: a cell appended to it prints, as JSON, a few of the values it computed, checked here."""

import ast
import json
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
RESULT = "notebook result: "

# Per notebook: the expression, over its variables, whose value the appended cell prints; the check of that value.
CHECKS = {
    "build_a_diagram": (
        "{label: float(log.signals['handle_position'][0, 2] - log.signals['handle_position'][-1, 2]) "
        "for label, log in logs.items()}",
        # Compensated the handle holds (README: within a few hundredths of a mm); uncompensated it falls.
        lambda fall: abs(fall["gravity compensated"]) < 1e-4 and fall["uncompensated"] > 0.1),
    "delta_active_compensation": (
        "{'chosen': study['chosen_spacing_m'], 'spacings': list(study['spacing_m']), "
        "'errors': [float(e) for e in study['max_deviation_N']], "
        "'none': moved['cases']['none']['max_z_force_N'], 'combined': moved['cases']['combined']['max_z_force_N'], "
        "'deviation': shown['max_deviation_N']}",
        # A finer grid interpolates better (the quick spacings may all miss 0.1 N: no spacing chosen), and the
        # combined compensation leaves the hand less to hold than none.
        lambda r: (r["chosen"] is None or r["chosen"] in r["spacings"]) and r["errors"][0] < r["errors"][-1]
        and r["combined"] < r["none"]
        and set(r["deviation"]) == {"z", "x", "y"} and max(r["deviation"].values()) < 6.0),
    "delta_passive_compensation": (
        "{'reduction': result['reduction_percent'], 'f_n': result['chosen']['f_n_N'], "
        "'none': result['max_torque_none_Nm'], 'passive': result['max_torque_passive_Nm']}",
        # The counterweights lower the largest motor torque: a negative relative change.
        lambda r: r["reduction"] < 0 and r["f_n"] > 0 and r["passive"] < r["none"]),
    "five_link_evaluation": (
        "{'volume': evaluation['workspace_volume_m3'], 'bandwidth': evaluation['bandwidth_Hz'], "
        "'cases': sorted(parasitic['cases'])}",
        lambda r: r["volume"] > 0 and all(v > 0 for v in r["bandwidth"].values()) and len(r["cases"]) == 3),
    "haptic_rendering": (
        "(lambda inside: {'contacts': int(inside.sum()), 'slope': float(np.polyfit(wall_depth[inside], "
        "force[inside, 2], 1)[0]), 'K': float(K)})(wall_depth > 1e-3)",
        # The wall pushes back with its stiffness where the handle is inside it.
        lambda r: r["contacts"] > 0 and abs(r["slope"] / r["K"] - 1) < 0.2),
    "identification": (
        "[(float(value), float(true), float(nominal)) for _, value, true, nominal in rows]",
        # The identified base parameters are nearer the device's than the drawing's are.
        lambda rows: rows and max(abs(v / t - 1) for v, t, _ in rows) < 0.05
        and max(abs(v / t - 1) for v, t, _ in rows) < max(abs(n / t - 1) for _, t, n in rows)),
}


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path, monkeypatch):
    monkeypatch.setenv("HAPTICSIM_QUICK", "1")
    monkeypatch.setenv("HAPTICSIM_OUT", str(tmp_path))
    notebook = nbformat.read(path, as_version=4)
    expression, check = CHECKS[path.stem]
    notebook.cells.append(nbformat.v4.new_code_cell(f"import json as _json\nprint({RESULT!r} + _json.dumps({expression}))"))
    NotebookClient(notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any(o.output_type == "display_data" and "image/png" in o.get("data", {}) for o in outputs)
    printed = "".join(o.get("text", "") for o in notebook.cells[-1].get("outputs", []) if o.output_type == "stream")
    value = json.loads(printed.split(RESULT, 1)[1])
    assert check(value), value


def test_every_notebook_has_its_check():
    assert sorted(CHECKS) == [p.stem for p in NOTEBOOKS]


def test_there_is_a_notebook():
    # Guards the parametrization above: an empty notebooks/ would silently test nothing.
    assert NOTEBOOKS, "notebooks/ holds no notebook"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_uses_only_the_public_api(path):
    # The API's names outlive the modules behind them: a notebook imports `hapticsim`, never a module of it.
    notebook = nbformat.read(path, as_version=4)
    code = "\n".join(cell.source for cell in notebook.cells if cell.cell_type == "code")
    imported = {alias.name for node in ast.walk(ast.parse(code)) if isinstance(node, ast.Import)
                for alias in node.names}
    imported |= {node.module for node in ast.walk(ast.parse(code)) if isinstance(node, ast.ImportFrom)}
    assert "hapticsim" in imported
    assert not [name for name in imported if name.startswith("hapticsim.")]
    assert not re.search(r"hapticsim\.(diagrams|systems|hardware)\b", code)
