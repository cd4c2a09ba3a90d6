"""Blender sculpt tools <-> libautosculpt brush types.

Only tools whose effect matches one of the library's brushes are mapped; every
other tool is recorded as "unknown:<TOOL>" and never hinted.
"""

# Blender's Brush.sculpt_tool -> the session format's brush name.
TOOL_TO_BRUSH = {
    "DRAW": "draw",
    "CLAY": "clay",
    "CLAY_STRIPS": "clay",
    "CREASE": "crease",
    "SMOOTH": "smooth",
    "FLATTEN": "flatten",
    "INFLATE": "inflate",
    "GRAB": "grab",
    "SNAKE_HOOK": "snake_hook",
}

# The session format's brush name -> the Blender tool a hint is performed with.
BRUSH_TO_TOOL = {
    "draw": "DRAW",
    "clay": "CLAY",
    "crease": "CREASE",
    "smooth": "SMOOTH",
    "flatten": "FLATTEN",
    "inflate": "INFLATE",
    "grab": "GRAB",
    "snake_hook": "SNAKE_HOOK",
    "drag": "SNAKE_HOOK",  # Blender has no drag brush; snake hook is the nearest freeform tool
}

FREEFORM = {"grab", "snake_hook", "drag"}

# Brush.direction values that flip a brush's default effect (Ctrl flips it once more).
NEGATIVE_DIRECTIONS = {"SUBTRACT", "DEFLATE", "CONTRAST"}


def brush_negative(brush):
    """Whether a Blender brush is set to the opposite of its default effect."""
    return getattr(brush, "direction", "ADD") in NEGATIVE_DIRECTIONS


def brush_of_tool(sculpt_tool):
    """The library brush name for a Blender sculpt tool, or 'unknown:<TOOL>'."""
    return TOOL_TO_BRUSH.get(sculpt_tool, "unknown:" + str(sculpt_tool))


def is_known(brush):
    return not brush.startswith("unknown:")


def mode_of(brush):
    return "freeform" if brush in FREEFORM else "surface"
