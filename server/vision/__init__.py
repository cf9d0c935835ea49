"""Vision: overhead camera frames to a tracked world (segment, blobs, identify, track)."""
