# SPDX-License-Identifier: MIT
#
# Decodes a binary frame of protocol v1 (proto/README.md, "Binary frames"): a 24-byte header,
# one record an agent, then, in binary_version 2, sections of a tag and a length, of which the
# ground section (contacts and ground) is read and any other skipped. Little-endian throughout.
# The values stay in the stream's coordinates (glTF's); axes.gd maps them to Godot's.
#
# decode() returns null for a message that breaks the layout, else
# {seq, t, agents: [{id, action, phase, root: Vector3, rot: [Quat x 17],
#                    contacts?: [l_heel, l_toe, r_heel, r_toe], ground_position?: Vector3,
#                    ground_yaw?, ground_velocity?: Vector3}]}
# where the ground members are there only when the frame carried its ground section.

const MAGIC = 0x314D5250  # "PRM1"
const GROUND_TAG = 0x31444E47  # "GND1"
const HEADER_BYTES = 24
const JOINTS = 17
const RECORD_BYTES = 292  # a record without its id: lengths, action, phase, root, rotations
const GROUND_BYTES = 24  # an agent's share of the ground section
const ACTIONS = ["stand", "start", "step", "adapt", "reach"]


static func decode(bytes: PoolByteArray):
	var size := bytes.size()
	if size < HEADER_BYTES:
		return null
	var buf := StreamPeerBuffer.new()
	buf.data_array = bytes
	buf.big_endian = false
	if buf.get_u32() != MAGIC:
		return null
	var seq := buf.get_u32()
	var t := buf.get_double()
	var count := buf.get_u32()
	var frame := {"seq": seq, "t": t, "agents": []}
	if count * (RECORD_BYTES + 4) > size - HEADER_BYTES:
		return null  # more agents than the message has room for

	var r := HEADER_BYTES
	for i in range(count):
		if r + 4 > size:
			return null
		buf.seek(r)
		var id_length := buf.get_u16()
		var action := buf.get_u8()
		var padded := (id_length + 3) & ~3
		if id_length < 1 or id_length > 64 or r + RECORD_BYTES + padded > size:
			return null
		var id := bytes.subarray(r + 4, r + 3 + id_length).get_string_from_utf8()
		buf.seek(r + 4 + padded)
		var agent := {"id": id, "action": ACTIONS[action] if action < ACTIONS.size() else "unknown"}
		agent.phase = buf.get_float()
		var root := read_floats(buf, 3)
		agent.root = Vector3(root[0], root[1], root[2])
		agent.rot = []
		for j in range(JOINTS):
			var q := read_floats(buf, 4)
			agent.rot.append(Quat(q[0], q[1], q[2], q[3]))
		frame.agents.append(agent)
		r += RECORD_BYTES + padded

	# Sections, back to back up to the end (none in binary_version 1).
	while r < size:
		if r + 8 > size:
			return null
		buf.seek(r)
		var tag := buf.get_u32()
		var length := buf.get_u32()
		if r + 8 + length > size:
			return null
		if tag == GROUND_TAG:
			if length != GROUND_BYTES * count:
				return null
			for i in range(count):
				read_ground(buf, r + 8 + GROUND_BYTES * i, frame.agents[i])
		r += 8 + length
	return frame


static func read_ground(buf: StreamPeerBuffer, e: int, agent: Dictionary) -> void:
	buf.seek(e)
	var bits := buf.get_u8()
	agent.contacts = [bool(bits & 1), bool(bits & 2), bool(bits & 4), bool(bits & 8)]
	buf.seek(e + 4)
	var g := read_floats(buf, 5)
	agent.ground_position = Vector3(g[0], 0, g[1])
	agent.ground_yaw = g[2]
	agent.ground_velocity = Vector3(g[3], 0, g[4])


# The next n float32s of buf, in order.
static func read_floats(buf: StreamPeerBuffer, n: int) -> Array:
	var out := []
	for i in range(n):
		out.append(buf.get_float())
	return out
