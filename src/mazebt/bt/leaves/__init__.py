"""Leaf types. Every module here is imported by :func:`mazebt.bt.registry.leaf_types`, so a leaf
class decorated with :func:`mazebt.bt.registry.register` in any module of this package is
available to tree files without further wiring. Modules whose name starts with ``_`` are skipped.
"""
