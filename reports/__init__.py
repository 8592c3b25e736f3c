"""The report: tables, figures, markdown and html rendered from results.json (reads only)."""
