# SPDX-License-Identifier: MIT
#
# godot-gltf-check.gd - the Godot side of godot-gltf-check.py: loads the scene Godot's editor
# imported from a glTF file prim wrote, and writes what it holds as JSON, for the Python side
# to judge:
#
#   godot3-server --path PROJECT -s res://godot-gltf-check.gd -- res://NAME.glb FRAMES FPS OUT.json
#
# OUT.json holds JSON lines. The first: {skeletons: [{name, bones, parents}], meshes: [{name,
# skeleton}] (the skeleton a skinned mesh is bound to, "" for none), animations: [{name,
# length, tracks: [{path, keys}]}]}. Then one a frame played by the first AnimationPlayer's
# first animation, seeking to frame / FPS: [joint] [x, y, z], each joint the first skeleton's
# bone in world space (its global transform times get_bone_global_pose), with 9 decimals
# (Godot's JSON writer keeps 6 significant digits). Exits 1 when the scene does not load.
extends SceneTree


func _init() -> void:
	var args := Array(OS.get_cmdline_args())
	var at := args.find("--")
	var scene = load(args[at + 1])
	if scene == null:
		printerr("godot-gltf-check: cannot load " + args[at + 1])
		quit(1)
		return
	var root: Node = scene.instance()
	get_root().add_child(root)
	var skeletons := []
	var meshes := []
	var players := []
	var stack := [root]
	while not stack.empty():
		var node: Node = stack.pop_back()
		if node is Skeleton:
			skeletons.append(node)
		elif node is MeshInstance:
			meshes.append(node)
		elif node is AnimationPlayer:
			players.append(node)
		stack += node.get_children()

	var doc := {"skeletons": [], "meshes": [], "animations": []}
	for skeleton in skeletons:
		var names := []
		var parents := []
		for i in range(skeleton.get_bone_count()):
			names.append(skeleton.get_bone_name(i))
			parents.append(skeleton.get_bone_parent(i))
		doc.skeletons.append({"name": skeleton.name, "bones": names, "parents": parents})
	for mesh in meshes:
		var bound = mesh.get_node_or_null(mesh.skeleton) if mesh.skin != null else null
		doc.meshes.append({"name": mesh.name, "skeleton": bound.name if bound is Skeleton else ""})
	for player in players:
		for name in player.get_animation_list():
			var animation: Animation = player.get_animation(name)
			var tracks := []
			for t in range(animation.get_track_count()):
				tracks.append({"path": str(animation.track_get_path(t)),
						"keys": animation.track_get_key_count(t)})
			doc.animations.append({"name": name, "length": animation.length, "tracks": tracks})

	var frames := []
	if not skeletons.empty() and not players.empty() and not doc.animations.empty():
		var skeleton: Skeleton = skeletons[0]
		var player: AnimationPlayer = players[0]
		player.play(player.get_animation_list()[0])
		for f in range(int(args[at + 2])):
			player.seek(f / float(args[at + 3]), true)
			var joints := []
			for j in range(skeleton.get_bone_count()):
				var p := (skeleton.global_transform * skeleton.get_bone_global_pose(j)).origin
				joints.append("[%.9f, %.9f, %.9f]" % [p.x, p.y, p.z])
			frames.append("[" + PoolStringArray(joints).join(", ") + "]")
	var out := File.new()
	out.open(args[at + 4], File.WRITE)
	out.store_line(to_json(doc))
	for frame in frames:
		out.store_line(frame)
	out.close()
	quit(0)
