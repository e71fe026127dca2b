"""abs-cosim mu-slip and build: the table, JSON, plots, and one-line errors with a non-zero exit."""

import json
import math
import subprocess
import sys

import pytest

from abs_cosim.apps.cli import main


def run_cli(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_default_prints_table_4_3(capsys):
    code, out, err = run_cli(capsys, "mu-slip")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert lines[1].split()[2:] == ["30", "26", "22", "18", "14", "10"]
    assert lines[2].split()[2:] == ["1.0000", "0.9199", "0.8400", "0.7608", "0.6827", "0.6070"]
    lams = [float(x) for x in lines[3].split()[3:]]
    assert lams == pytest.approx([0.1533, 0.1619, 0.1732, 0.1895, 0.2134, 0.2516], abs=5e-4)


def test_json_output(capsys):
    code, out, _ = run_cli(capsys, "mu-slip", "--json", "--v", "30", "10")
    rows = json.loads(out)
    assert code == 0
    assert [set(r) for r in rows] == [{"v", "mu_peak", "slip_peak"}] * 2
    assert rows[0]["v"] == 30.0 and rows[0]["mu_peak"] == pytest.approx(1.0000, abs=5e-4)


@pytest.mark.parametrize("tire", ["lugre-steady", "lugre-distributed", "lugre-lumped", "magic-formula"])
def test_every_tire(capsys, tire):
    code, out, _ = run_cli(capsys, "mu-slip", "--tire", tire, "--json", "--v", "20", "--cells", "60")
    assert code == 0
    row = json.loads(out)[0]
    # eq. 3.4.11 at 20 m/s; its 60-cell discretisation 4.4e-4 below (first-order upwind); Appendix B
    expected = {"lugre-steady": 0.80028, "lugre-distributed": 0.79983, "magic-formula": 1.05728}
    if tire in expected:
        assert row["mu_peak"] == pytest.approx(expected[tire], abs=1e-5)
    else:  # no interior peak (erratum 13): at 20 m/s the largest value is the locked wheel's
        locked = 0.35 + 0.15 * math.exp(-math.sqrt(20 / 10)) + 0.011 * 20
        assert row["slip_peak"] == pytest.approx(1.0) and row["mu_peak"] == pytest.approx(locked, rel=1e-9)


def test_theta_and_slip_bound(capsys):
    _, out, _ = run_cli(capsys, "mu-slip", "--json", "--v", "20", "--theta", "0.6", "--slip-max", "0.1")
    row = json.loads(out)[0]
    assert row["slip_peak"] == pytest.approx(0.1)  # the peak (~0.18) lies beyond the bound


def test_plot_and_compare(capsys, tmp_path):
    png = tmp_path / "sub" / "mu.png"
    code, out, _ = run_cli(capsys, "mu-slip", "--plot", str(png), "--compare", "--preset", "table-3.1-corrected")
    assert code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert "Magic Formula, table-b.5" in out and "mu_peak 1.0573 at lambda 0.1030" in out


def test_as_printed_preset_is_shown_with_a_warning(capsys):
    code, out, err = run_cli(capsys, "mu-slip", "--preset", "table-3.1-as-printed", "--json", "--v", "20")
    assert code == 0 and "erratum 8" in err
    assert json.loads(out)[0]["mu_peak"] > 9


@pytest.mark.parametrize("args, message", [
    (["mu-slip", "--theta", "-1"], "theta = -1 is out of range: allowed (0, inf)"),
    (["mu-slip", "--theta", "nan"], "theta = nan is out of range"),
    (["mu-slip", "--preset", "wet"], "preset = 'wet' is not a known value: allowed one of 'table-4.2'"),
    (["mu-slip", "--tire", "pacejka"], "tire = 'pacejka' is not a known value"),
    (["mu-slip", "--v", "0"], "v = 0 is out of range: allowed (0, inf)"),
    (["mu-slip", "--slip-max", "2"], "slip_max = 2 is out of range: allowed (0, 1]"),
    (["mu-slip", "--tire", "lugre-distributed", "--cells", "0"], "n_cells = 0 is out of range"),
    (["mu-slip", "--theta", "x"], "argument --theta: invalid float value: 'x'"),
    (["build", "NoSuchTire"], "unknown model NoSuchTire"),
    ([], "a command is required"),
])
def test_user_mistakes_give_one_line_and_exit_2(capsys, args, message):
    code, out, err = run_cli(capsys, *args)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("abs-cosim: error: ")
    assert message in err


def test_the_installed_command_runs(tmp_path):
    done = subprocess.run([sys.executable, "-m", "abs_cosim", "mu-slip", "--theta", "-2"],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr == "abs-cosim: error: theta = -2 is out of range: allowed (0, inf)\n"


@pytest.mark.parametrize("command, shown", [
    ("run", ["{cosim,reference,libcosim,fmpy-ssp,container}", "{gauss-seidel,jacobi}"]),
    ("compare", ["{cosim,reference,libcosim,fmpy-ssp,container}",
                 "{scenario,none,pi,pi-as-coded,smc,rule-based,bang-bang}"]),
    ("mu-slip", ["{lugre-steady,lugre-distributed,lugre-lumped,lugre-2d,magic-formula"]),
    ("report", ["{comparison,reproduction,open-loop,robustness,car,full-vehicle,importers,sweeps,benchmarks}"]),
    ("validate", ["{fmpy-validate,fmutool-check,fmpy-simulate"]),
])
def test_help_lists_the_allowed_values(capsys, command, shown):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"])
    assert done.value.code == 0
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps long metavars
    for values in shown:
        assert values in text, values


@pytest.mark.parametrize("args, line", [
    (["run", "thesis-pi", "--engine", "euler"],
     "abs-cosim: error: engine = 'euler' is not a known value: allowed one of 'cosim', 'reference', 'libcosim', "
     "'fmpy-ssp', 'container'\n"),
    (["compare", "thesis-pi", "--v0", "0"], "abs-cosim: error: v0 = 0 is out of range: allowed (0, inf)\n"),
    (["run", "thesis-pi", "--step", "x"],
     "abs-cosim: error: argument --step: invalid float value: 'x' (see 'abs-cosim run --help')\n"),
])
def test_a_refused_option_is_our_line_without_argparse_s_prefix(capsys, args, line):
    assert main(args) == 2
    assert capsys.readouterr().err == line
