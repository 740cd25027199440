"""The package's version and how to cite it, in a module of their own at the bottom of the layout:
any module may read them without importing the package root, which sits at the top (its lazy names
reach the whole package). ``backhand.__version__`` and ``backhand.__citation__`` are these."""

__version__ = "0.1.0"
__citation__ = ("Glynn, J. A. (2007). A 3D subject-specific simulation model of one-handed tennis backhand "
                "groundstrokes. PhD thesis, Loughborough University. Software: backhand " + __version__ +
                " (see CITATION.cff).")
