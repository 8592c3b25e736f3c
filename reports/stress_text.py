"""The text of `python -m verification stability --stress`: the stress battery's tables.

Without it the command ran the battery (340 s on 2 shared cores, 2026-12-16) and printed
only the preset table: its results reached `--json` alone.
"""

from __future__ import annotations

from reports.tables import text_table


def stress_text(summary: dict) -> str:
    """Energy runs, random scenes, explicit GS4-2 runs and the failures, as text tables."""
    runs = summary.get("energy_runs", [])
    parts = ["Energy stress (insulated, source-free; rho_inf = 1: stored energy never rises, "
             "rho_inf = 0: its GS4 energy never rises; rise relative to E0):",
             text_table(["model", "geometry", "solver", "rho_inf", "steps", "E_end / E0",
                         "max energy rise", "max G rise", "finite"],
                        [[r["model"], r["geometry"], r["solver"], r["rho_inf"], r["steps"],
                          r["E_end_over_E0"], r["max_energy_rise"], r["max_G_energy_rise"],
                          r["finite"]] for r in runs])]
    rand = summary.get("random_scenes", [])
    ran = [r for r in rand if r.get("ok")]
    refused = [r for r in rand if not r.get("ok")]
    parts.append(f"Random scenes: {len(rand)} runs, {len(ran)} ran "
                 f"({sum(1 for r in ran if r['within'])} within their error bound), "
                 f"{len(refused)} refused ({sum(1 for r in refused if r['one_line'])} with a "
                 "one-line message).")
    explicit = summary.get("explicit", [])
    if explicit:
        parts.append("Explicit GS4-2 around its critical step (factor x dt_crit):")
        parts.append(text_table(["factor", "dt", "steps", "refused", "amplitude"],
                                [[r["factor"], r["dt"], r["steps"], r.get("refused"),
                                  r.get("amplitude")] for r in explicit]))
    bad = summary.get("failures", [])
    parts.append(f"Failures: {len(bad)}" + ("" if not bad else ": " + "; ".join(
        " ".join(str(r.get(k)) for k in ("model", "geometry", "solver", "rho_inf", "message")
                 if r.get(k) is not None) for r in bad)))
    return "\n".join(parts)
