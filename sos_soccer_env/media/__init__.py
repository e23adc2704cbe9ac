"""Media (floor 3): replay files (``replay``), GIF and MP4 export (``video``), training
plots (``plots``). Imports ``envs``, ``teams`` and ``_core`` only.
"""
