# A wall polygon, world frame, metres.
Vector2[] vertices
