"""The one compiled part of hbexu, the pair gaps' extension (``hbexu.contact.pairs.GAP_KERNEL``); everything else
is in pyproject.toml. Optional: without a C compiler the package installs and computes the gaps in numpy."""

from setuptools import Extension, setup

setup(ext_modules=[Extension("hbexu.contact._gapkernel", sources=["hbexu/contact/_gapkernel.c"], optional=True)])
