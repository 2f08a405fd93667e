# SPDX-License-Identifier: MIT
#
# One streamed agent as a Godot Skeleton, in Godot's axes (axes.gd): the bones of welcome's
# skeleton (names, parents, and rests that are the offsets with an identity basis) and, each
# frame, the agent's pose: every bone's pose is its local rotation, and the root's pose carries
# the root position too. get_bone_global_pose(j) is then joint j as the stream's own forward
# kinematics places it (proto/engines.md, "Composition": global = parent_global * local), and
# the node's transform places the stream's world in the scene. The ground and contacts of the
# latest frame are kept for character controllers and foot IK.
extends Skeleton

const Axes = preload("res://prim/axes.gd")

var agent_id := ""
var action := "stand"  # stand, start, step, adapt or reach
var phase := 0.0
var contacts := [false, false, false, false]  # l_heel, l_toe, r_heel, r_toe on the floor
var ground_position := Vector3()  # the root on the floor
var ground_yaw := 0.0  # the body's facing, as rotation.y of a node that looks along its -Z
var ground_velocity := Vector3()
var bone_ends := {}  # a leaf bone's index -> where the bone ends, in the bone's own frame


func build(id: String, joints: Array) -> void:
	agent_id = id
	for joint in joints:
		var i := get_bone_count()
		add_bone(joint.name)
		if joint.parent != null:
			set_bone_parent(i, find_bone(joint.parent))
		set_bone_rest(i, Transform(Basis(), Axes.point(vector(joint.offset))))
		if joint.has("end"):
			bone_ends[i] = Axes.point(vector(joint.end))


# agent: one agent of a frame as binary_frame.gd decodes it.
func apply(agent: Dictionary) -> void:
	for i in range(get_bone_count()):
		var origin := Axes.point(agent.root) if get_bone_parent(i) < 0 else Vector3()
		set_bone_pose(i, Transform(Basis(Axes.rotation(agent.rot[i])), origin))
	action = agent.action
	phase = agent.phase
	if agent.has("contacts"):
		contacts = agent.contacts
		ground_position = Axes.point(agent.ground_position)
		ground_yaw = agent.ground_yaw
		ground_velocity = Axes.point(agent.ground_velocity)


static func vector(xyz: Array) -> Vector3:
	return Vector3(xyz[0], xyz[1], xyz[2])
