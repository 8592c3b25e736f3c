"""The verification harness: driver (one run), exact, studies, diagnostics, bench."""
