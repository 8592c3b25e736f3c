"""`stability --stress` prints the stress battery it ran (it had printed the presets only)."""

import verification.diagnostics.stress as stress
from reports.stress_text import stress_text
from verification.driver.cli import main

SUMMARY = {
    "energy_runs": [{"model": "cattaneo", "geometry": "bar", "solver": "mps", "rho_inf": 1.0,
                     "steps": 100000, "E_end_over_E0": 0.999, "max_energy_rise": 3e-15,
                     "max_G_energy_rise": None, "finite": True}],
    "random_scenes": [{"ok": True, "within": True}, {"ok": False, "one_line": True,
                                                     "message": "bad dt"}],
    "explicit": [{"factor": 0.9, "dt": 1e-4, "steps": 10, "refused": False,
                  "amplitude": 1.0}],
    "failures": [{"model": "jeffreys", "geometry": "plate", "solver": "fem", "rho_inf": 0.0}],
}


def test_the_stress_text_holds_every_part():
    text = stress_text(SUMMARY)
    assert "cattaneo" in text and "3e-15" in text.replace("3.000e-15", "3e-15"), text
    assert "2 runs, 1 ran (1 within their error bound), 1 refused (1 with a" in text, text
    assert "Failures: 1: jeffreys plate fem 0.0" in text, text


def test_stability_stress_prints_the_battery(monkeypatch, capsys):
    monkeypatch.setattr(stress, "stress_summary", lambda: SUMMARY)
    assert main(["stability", "--stress"]) == 0
    out = capsys.readouterr().out
    assert "crank-nicolson" in out and "Energy stress" in out and "Failures: 1" in out, out
