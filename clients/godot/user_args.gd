# SPDX-License-Identifier: MIT
#
# The options given after `--` on Godot's command line (godot3 --path clients/godot --
# --url=ws://HOST:8081/v1/stream), as a dictionary of their names without the dashes; an
# option without `=value` maps to "".


static func parse() -> Dictionary:
	var options := {}
	var args := Array(OS.get_cmdline_args())
	var start := args.find("--")
	if start < 0:
		return options
	for i in range(start + 1, args.size()):
		var arg: String = args[i]
		if arg.begins_with("--"):
			var eq := arg.find("=")
			if eq < 0:
				options[arg.substr(2, arg.length() - 2)] = ""
			else:
				options[arg.substr(2, eq - 2)] = arg.substr(eq + 1, arg.length() - eq - 1)
	return options
