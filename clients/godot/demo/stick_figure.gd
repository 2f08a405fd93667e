# SPDX-License-Identifier: MIT
#
# Draws the parent Skeleton as lines, joint to joint and each leaf to its bone's end: enough to
# see a streamed character without a rigged model. A child of the Skeleton, so it draws in the
# skeleton's space, where get_bone_global_pose is.
extends ImmediateGeometry


func _ready() -> void:
	var material := SpatialMaterial.new()
	material.flags_unshaded = true
	material.albedo_color = Color(0.9, 0.5, 0.2)
	material_override = material


func _process(_delta: float) -> void:
	var skeleton: Skeleton = get_parent()
	clear()
	begin(Mesh.PRIMITIVE_LINES)
	for i in range(skeleton.get_bone_count()):
		var joint := skeleton.get_bone_global_pose(i)
		var parent := skeleton.get_bone_parent(i)
		if parent >= 0:
			add_vertex(skeleton.get_bone_global_pose(parent).origin)
			add_vertex(joint.origin)
		if skeleton.bone_ends.has(i):
			add_vertex(joint.origin)
			add_vertex(joint.xform(skeleton.bone_ends[i]))
	end()
