# SPDX-License-Identifier: MIT
#
# A client of primd's stream as a Godot node (protocol prim.v1, proto/README.md). It connects,
# says hello for binary frames of binary_version 2 (with contacts and ground), and keeps one
# child Skeleton (character.gd) per agent of its session, posed by every frame and named after
# the agent. Commands take Godot's coordinates and return the `req` their reply will carry;
# replies and events arrive as message_received, the dictionaries the server sent. Everything
# runs on the main thread: the socket is polled in _process.
extends Spatial

const BinaryFrame = preload("res://prim/binary_frame.gd")
const Axes = preload("res://prim/axes.gd")
const Character = preload("res://prim/character.gd")

signal welcomed(welcome)  # the welcome message: session, secret, rate_hz, skeleton, ...
signal character_added(character)  # an agent's first frame; its Skeleton is a child by now
signal character_removed(character)  # its first frame without the agent; freed after this
signal frame_received(frame)  # a decoded frame, once the characters took its poses
signal message_received(message)  # every JSON message after welcome: replies, events, errors
signal closed(reason)  # the connection ended or could not be made

export var url := "ws://127.0.0.1:8081/v1/stream"
export var session := ""  # join this session (with its secret); empty: make a new one
export var secret := ""
export var token := ""  # when the server asks for one
export var connect_on_ready := true

var welcome = null  # the welcome message, once hello is answered
var characters := {}  # agent id -> its Skeleton

var _socket := WebSocketClient.new()
var _last_req := 0
var _close_code := -1  # what the server's close frame said, if it sent one


func _ready() -> void:
	_socket.connect("connection_established", self, "_on_established")
	_socket.connect("data_received", self, "_on_data")
	_socket.connect("connection_closed", self, "_on_closed")
	_socket.connect("connection_error", self, "_on_error")
	_socket.connect("server_close_request", self, "_on_close_request")
	# Inbound 4 MiB and 256 messages between two polls: a dozen frames of a thousand agents
	# (some 320 KB each), or four seconds of a few agents' at 60 Hz.
	_socket.set_buffers(4096, 256, 64, 256)
	if connect_on_ready:
		# Deferred, so that the parent's _ready (which runs after this) can set url and session.
		call_deferred("connect_to_server")


func connect_to_server() -> int:
	return _socket.connect_to_url(url, PoolStringArray(["prim.v1"]))


func _process(_delta: float) -> void:
	if _socket.get_connection_status() != NetworkedMultiplayerPeer.CONNECTION_DISCONNECTED:
		_socket.poll()


# Commands. Positions and targets are Godot points; yaw is rotation.y of the way to face.
# Numbers go out as Godot's JSON writes them, to 6 significant digits: a millimetre within the
# protocol's 1000 m.

func spawn(id: String, position: Vector3, yaw := 0.0) -> int:
	var p := Axes.point(position)
	return send({"type": "spawn", "id": id, "position": [p.x, p.z], "heading_rad": yaw})


func goal(id: String, target: Vector3) -> int:
	var p := Axes.point(target)
	return send({"type": "goal", "id": id, "target": [p.x, p.y, p.z]})


func stop(id: String) -> int:
	return send({"type": "stop", "id": id})


func despawn(id: String) -> int:
	return send({"type": "despawn", "id": id})


func bye() -> int:
	return send({"type": "bye"})


func send(message: Dictionary) -> int:
	_last_req += 1
	message.req = _last_req
	var peer := _socket.get_peer(1)
	peer.set_write_mode(WebSocketPeer.WRITE_MODE_TEXT)
	peer.put_packet(to_json(message).to_utf8())
	return _last_req


func _on_established(_protocol: String) -> void:
	var hello := {"type": "hello", "format": "binary", "binary_version": 2}
	if session != "":
		hello.session = session
		hello.secret = secret
	if token != "":
		hello.token = token
	send(hello)


func _on_data() -> void:
	var peer := _socket.get_peer(1)
	while peer.get_available_packet_count() > 0:
		var packet := peer.get_packet()
		if peer.was_string_packet():
			_on_message(packet.get_string_from_utf8())
		else:
			_on_frame(packet)


func _on_message(text: String) -> void:
	var parsed := JSON.parse(text)
	if parsed.error != OK or typeof(parsed.result) != TYPE_DICTIONARY:
		push_warning("prim: a message that is not a JSON object: " + text.left(200))
		return
	var message: Dictionary = parsed.result
	if message.get("type") == "welcome":
		welcome = message
		emit_signal("welcomed", message)
	else:
		emit_signal("message_received", message)


func _on_frame(packet: PoolByteArray) -> void:
	var frame = BinaryFrame.decode(packet)
	if frame == null:
		push_warning("prim: a binary frame that breaks the layout of proto/README.md")
		return
	var present := {}
	for agent in frame.agents:
		var character = characters.get(agent.id)
		if character == null:
			character = _add_character(agent.id)
		character.apply(agent)
		present[agent.id] = true
	for id in characters.keys():
		if not present.has(id):
			var gone = characters[id]
			characters.erase(id)
			emit_signal("character_removed", gone)
			remove_child(gone)
			gone.queue_free()
	emit_signal("frame_received", frame)


func _add_character(id: String) -> Skeleton:
	var character := Character.new()
	character.name = id
	character.build(id, welcome.skeleton.joints)
	add_child(character)
	characters[id] = character
	emit_signal("character_added", character)
	return character


func _on_close_request(code: int, _reason: String) -> void:
	_close_code = code


func _on_closed(_was_clean: bool) -> void:
	if _close_code >= 0:
		emit_signal("closed", "closed by the server with code %d" % _close_code)
	else:
		emit_signal("closed", "the connection dropped")


func _on_error() -> void:
	emit_signal("closed", "could not connect to " + url)
