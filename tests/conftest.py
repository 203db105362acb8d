import os

# Tests must never pick up third-party plugins installed on the machine.
os.environ.setdefault("HRI_DISABLE_PLUGIN_AUTOLOAD", "1")
# headless rendering
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
