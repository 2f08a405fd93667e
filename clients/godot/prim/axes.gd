# SPDX-License-Identifier: MIT
#
# The change of coordinates between the stream and Godot (proto/engines.md, "Changing
# coordinates"). The stream is glTF's: +Y up, a character faces +Z. A Godot character faces -Z,
# so the map is a half turn about +Y: a point (x, y, z) becomes (-x, y, -z) and a rotation
# [x, y, z, w] becomes (-x, y, -z, w). A half turn is its own inverse, so the same map takes
# Godot's points back to the stream's. Headings need no map: the stream's heading h faces
# (sin h, 0, cos h), in Godot's axes (-sin h, 0, -cos h), the -basis.z (the front) of a node
# whose rotation.y is h.


static func point(v: Vector3) -> Vector3:
	return Vector3(-v.x, v.y, -v.z)


static func rotation(q: Quat) -> Quat:
	return Quat(-q.x, q.y, -q.z, q.w)
