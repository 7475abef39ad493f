"""The packaged circuit library (installed as ``nwn_circuits``): YAML data only, no model code.

``nwn_dsl.library`` finds these files with :mod:`importlib.resources`; ``nwn circuits --copy DIR``
copies them out for editing.
"""
