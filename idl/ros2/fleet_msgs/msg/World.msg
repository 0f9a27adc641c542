# The map the daemon serves (fleet/world).
string name
Vector2 bounds_min      # metres
Vector2 bounds_max      # metres
Wall[] walls
float64 control_period  # s
