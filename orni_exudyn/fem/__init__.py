"""Finite-element kernels (pure numpy/scipy, no Exudyn): beam, shell, mesh, assembly.

DOF order per node everywhere: [ux, uy, uz, rx, ry, rz] (6 DOF per node), global DOF
index = 6*node + k.
"""
