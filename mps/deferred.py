"""A CSR matrix built on first use: operators a run may never touch cost nothing until then.

`DeferredCSR(build)` is a `scipy.sparse.csr_matrix` whose contents are `build()`, called
once, the first time anything reads the matrix (its shape, data, a product, a conversion);
it is then that matrix in every respect. Passing it around (dataclass fields,
`dataclasses.replace`) does not build it. The collocated SBP derivative pairs are built so
(`mps.collocated`): a Fourier run (F_T = 1) in the lab frame with the compact Laplacian
uses none of grad, div = -Q^T, and their CHOLMOD solve took 100 of 117 s CPU of the 24^3
cube MMS (measured). Pickling builds it and stores a plain CSR matrix.
"""

from __future__ import annotations

from collections.abc import Callable

import scipy.sparse as sp


class DeferredCSR(sp.csr_matrix):
    """csr_matrix(build()) on first use (module doc); scipy's own constructions of this
    class (copies, `_with_data`) take the csr_matrix arguments and are built at once."""

    def __init__(self, *args, build: Callable[[], sp.spmatrix] | None = None, **kw):
        if build is None:
            super().__init__(*args, **kw)
        else:
            self.__dict__["_deferred_build"] = build

    @property
    def built(self) -> bool:
        """False until the matrix has been built."""
        return "_deferred_build" not in self.__dict__

    def __getattr__(self, name: str):
        # reached only for attributes the instance lacks: before the build, all of its state
        build = self.__dict__.get("_deferred_build")
        if build is None or name.startswith("__"):  # probes (numpy's __array_*__) stay cheap
            raise AttributeError(name)
        matrix = sp.csr_matrix(build())
        del self.__dict__["_deferred_build"]
        self.__dict__.update(matrix.__dict__)
        return getattr(self, name)

    def __reduce__(self):
        """Pickle as the built plain csr_matrix."""
        self.shape  # noqa: B018 - builds
        return (sp.csr_matrix, ((self.data, self.indices, self.indptr), self.shape))
