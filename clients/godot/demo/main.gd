# SPDX-License-Identifier: MIT
#
# The demo scene: connects to primd (ws://127.0.0.1:8081/v1/stream, or `-- --url=...`), spawns
# one agent at the origin facing -Z and sends it from goal to goal, each time it has reached
# the last one; each character is drawn as a stick figure. Errors are printed.
extends Spatial

const UserArgs = preload("res://user_args.gd")
const StickFigure = preload("res://demo/stick_figure.gd")

# Targets in Godot's coordinates: y is the height the hand reaches for.
const GOALS = [Vector3(0.5, 0.9, -3.0), Vector3(2.5, 1.2, -1.0), Vector3(0.0, 0.5, 1.0)]

onready var client = $PrimClient
var _next_goal := 0


func _ready() -> void:
	var options := UserArgs.parse()
	if options.has("url"):
		client.url = options.url
	client.connect("welcomed", self, "_on_welcomed")
	client.connect("message_received", self, "_on_message")
	client.connect("character_added", self, "_on_character_added")
	client.connect("closed", self, "_on_closed")
	$Camera.look_at_from_position(Vector3(3.5, 2.0, 3.0), Vector3(0.5, 0.8, -1.0), Vector3.UP)


func _on_welcomed(welcome: Dictionary) -> void:
	print("prim: joined session %s at %s Hz" % [welcome.session, welcome.rate_hz])
	client.spawn("walker", Vector3(), 0.0)


func _on_message(message: Dictionary) -> void:
	match message.get("type"):
		"spawned", "reached":
			if message.type == "reached":
				print("prim: walker reached its goal in frame %d" % message.seq)
			client.goal("walker", GOALS[_next_goal])
			_next_goal = (_next_goal + 1) % GOALS.size()
		"error":
			printerr("prim: %s: %s" % [message.code, message.message])


func _on_character_added(character: Skeleton) -> void:
	character.add_child(StickFigure.new())


func _on_closed(reason: String) -> void:
	printerr("prim: " + reason)
