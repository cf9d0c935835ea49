"""The live console (``maps-console serve``): the match loop, its API and the live stream."""
