"""The one compiled part of hbexu, the pair gaps' extension (``hbexu.contact.pairs.GAP_KERNEL``; it also holds the
rotation stacks of :mod:`hbexu.rotation_stacks`); everything else is in pyproject.toml. Optional: without a C
compiler the package installs and computes both in numpy."""

from setuptools import Extension, setup

setup(ext_modules=[Extension("hbexu.contact._gapkernel", sources=["hbexu/contact/_gapkernel.c"], optional=True)])
