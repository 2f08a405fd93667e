# SPDX-License-Identifier: MIT
#
# The Godot side of tests/integration/godot-test.py, which copies this folder into a copy of
# clients/godot as res://test/ and runs this scene headless. With the client of clients/godot it
# joins the session the test made, spawns agents (agent k at x = 1.5 k, turned 2.2 k rad),
# lets them stand for a second, sends each a goal 3 m ahead and to the side, stops the last
# one 4 s into the walk, and writes, for each frame that shows every agent, one JSON line: the
# frame's seq and t and, per agent, its action, phase, contacts and ground as the client
# decoded them, the Skeleton's global transform and every bone's get_bone_global_pose, as the
# engine computed them. After the frames asked for it despawns the agents and, once their
# Skeletons are gone and the stop was answered, says bye and quits with 0 when the server
# closes; on an error, or when not done by --timeout seconds, it quits with 1.
#
# Options after `--`: --url=WS_URL --session=ID --secret=HEX --agents=N --frames=N
# --out=FILE --timeout=SECONDS
extends Node

const UserArgs = preload("res://user_args.gd")
const PrimClient = preload("res://prim/client.gd")

const STAND_FRAMES = 60
const STOP_FRAME = STAND_FRAMES + 240

var client
var agents := 0
var frames_wanted := 0
var frames_written := 0
var stopped := false
var out := File.new()


func _ready() -> void:
	var options := UserArgs.parse()
	agents = int(options.agents)
	frames_wanted = int(options.frames)
	if out.open(options.out, File.WRITE) != OK:
		fail("cannot write " + options.out)
		return
	get_tree().create_timer(float(options.timeout)).connect("timeout", self, "fail",
			["timed out after %s s with %d frames written" % [options.timeout, frames_written]])
	client = PrimClient.new()
	client.url = options.url
	client.session = options.session
	client.secret = options.secret
	client.connect("welcomed", self, "_on_welcomed")
	client.connect("frame_received", self, "_on_frame")
	client.connect("message_received", self, "_on_message")
	client.connect("character_removed", self, "_on_character_removed")
	client.connect("closed", self, "_on_closed")
	add_child(client)


func start_position(k: int) -> Vector3:
	return Vector3(1.5 * k, 0, 0)


func start_yaw(k: int) -> float:
	return 2.2 * k


func _on_welcomed(welcome: Dictionary) -> void:
	if welcome.format != "binary" or welcome.get("binary_version") != 2.0:
		fail("welcome: not binary_version 2: " + to_json(welcome))
		return
	for k in range(agents):
		client.spawn("g%d" % k, start_position(k), start_yaw(k))


func _on_message(message: Dictionary) -> void:
	if message.type == "error":
		fail("error: " + to_json(message))
	elif message.type == "stopped":
		stopped = true


func _on_frame(frame: Dictionary) -> void:
	if frame.agents.size() < agents or frames_written >= frames_wanted:
		return
	if frames_written == STAND_FRAMES:
		for k in range(agents):
			# Ahead is -basis.z of a node turned by the yaw; the goal 3 m that way, 1 m aside.
			var basis := Basis(Vector3.UP, start_yaw(k))
			var target := start_position(k) - 3.0 * basis.z + 1.0 * basis.x
			client.goal("g%d" % k, Vector3(target.x, 0.6 + 0.3 * k, target.z))
	if frames_written == STOP_FRAME:
		client.stop("g%d" % (agents - 1))
	var lines := []
	for agent in frame.agents:
		var skeleton: Skeleton = client.characters[agent.id]
		var bones := []
		for i in range(skeleton.get_bone_count()):
			bones.append(transform_json(skeleton.get_bone_global_pose(i)))
		lines.append(('{"id": %s, "action": %s, "phase": %.9f, "contacts": %s, "ground": %s, '
				+ '"skeleton": %s, "names": %s, "parents": %s, "bones": [%s]}') % [
			to_json(agent.id), to_json(skeleton.action), skeleton.phase, to_json(skeleton.contacts),
			numbers([skeleton.ground_position.x, skeleton.ground_position.z,
				skeleton.ground_yaw, skeleton.ground_velocity.x, skeleton.ground_velocity.z]),
			transform_json(skeleton.global_transform), to_json(bone_names(skeleton)),
			to_json(bone_parents(skeleton)), PoolStringArray(bones).join(", ")])
	out.store_line('{"seq": %d, "t": %.9f, "agents": [%s]}'
			% [frame.seq, frame.t, PoolStringArray(lines).join(", ")])
	frames_written += 1
	if frames_written == frames_wanted:
		out.close()
		for k in range(agents):
			client.despawn("g%d" % k)


func _on_character_removed(_character: Skeleton) -> void:
	if client.characters.empty():
		if stopped:
			client.bye()
		else:
			fail("no stopped for the stop sent")


func _on_closed(reason: String) -> void:
	if frames_written < frames_wanted or not client.characters.empty():
		fail(reason)
	else:
		get_tree().quit(0)


func fail(why: String) -> void:
	printerr("frame_dump: " + why)
	get_tree().quit(1)


# A transform as 12 numbers: the basis' columns x, y, z, then the origin.
static func transform_json(t: Transform) -> String:
	var b := t.basis
	return numbers([b.x.x, b.x.y, b.x.z, b.y.x, b.y.y, b.y.z, b.z.x, b.z.y, b.z.z,
			t.origin.x, t.origin.y, t.origin.z])


# Godot's JSON writer keeps 6 significant digits; these keep 9 decimals.
static func numbers(values: Array) -> String:
	var texts := []
	for v in values:
		texts.append("%.9f" % v)
	return "[" + PoolStringArray(texts).join(", ") + "]"


static func bone_names(skeleton: Skeleton) -> Array:
	var names := []
	for i in range(skeleton.get_bone_count()):
		names.append(skeleton.get_bone_name(i))
	return names


static func bone_parents(skeleton: Skeleton) -> Array:
	var parents := []
	for i in range(skeleton.get_bone_count()):
		parents.append(skeleton.get_bone_parent(i))
	return parents
