"""Teaching and tooling layer: exercise checkers, the static book, the benchmark, the Binder/Colab
links (``hosting``), the command line.

It sits on top: it may import every other layer, and nothing imports it.
"""
