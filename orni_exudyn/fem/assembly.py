"""Sparse assembly of element matrices into global 6-DOF-per-node matrices."""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

DOF_PER_NODE = 6


def element_dofs(node_ids) -> np.ndarray:
    """Global DOF indices of an element given its node ids (6 DOF per node, node-major)."""
    node_ids = np.asarray(node_ids, dtype=np.int64)
    return (DOF_PER_NODE * node_ids[:, None] + np.arange(DOF_PER_NODE)[None, :]).ravel()


class SparseAssembler:
    """Collects element matrices in COO triplets and builds a symmetric CSR matrix.

    Usage::

        asm = SparseAssembler(n_nodes)
        asm.add(node_ids, Ke)     # Ke is (6*len(node_ids))^2, global frame
        K = asm.tocsr()
    """

    def __init__(self, n_nodes: int):
        self.n_dof = DOF_PER_NODE * int(n_nodes)
        self._rows: list[np.ndarray] = []
        self._cols: list[np.ndarray] = []
        self._vals: list[np.ndarray] = []

    def add(self, node_ids, Ke: np.ndarray) -> None:
        dofs = element_dofs(node_ids)
        Ke = np.asarray(Ke, dtype=float)
        if Ke.shape != (dofs.size, dofs.size):
            raise ValueError(f"element matrix shape {Ke.shape} does not match {dofs.size} DOFs")
        r, c = np.meshgrid(dofs, dofs, indexing="ij")
        self._rows.append(r.ravel())
        self._cols.append(c.ravel())
        self._vals.append(Ke.ravel())

    def add_diagonal(self, dofs, values) -> None:
        dofs = np.asarray(dofs, dtype=np.int64)
        self._rows.append(dofs)
        self._cols.append(dofs)
        self._vals.append(np.broadcast_to(np.asarray(values, float), dofs.shape).copy())

    def tocsr(self) -> sp.csr_matrix:
        if not self._vals:
            return sp.csr_matrix((self.n_dof, self.n_dof))
        A = sp.coo_matrix(
            (np.concatenate(self._vals), (np.concatenate(self._rows), np.concatenate(self._cols))),
            shape=(self.n_dof, self.n_dof),
        ).tocsr()
        A.sum_duplicates()
        return ((A + A.T) * 0.5).tocsr()
