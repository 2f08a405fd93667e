# SPDX-License-Identifier: MIT
#
# Interoperability: BVH and glTF files prim writes must load in independent readers and show
# the source take's motion. For each take below, export-expected writes the retargeted BVH
# and the source's joint positions (the truth) into the build folder, then three.js's
# BVHLoader (check-three.mjs, under node) and Blender's importer (blender-bvh-check.py)
# each read the BVH and compare. The glTF binary of a synthesized walk and of a take from
# each source family, written by prim synth and prim convert, goes through the Khronos
# glTF-Validator (validate-gltf.mjs), three.js's GLTFLoader (check-three-gltf.mjs) and
# Blender's glTF importer (blender-gltf-check.py) and Godot's (godot-gltf-check.py), compared
# with the same truth. The tests skip (77) without the motion capture (the walk needs none),
# without node or tests/interop/node_modules (npm ci --prefix tests/interop), without blender
# or without godot3-server.
export_expected = executable('export-expected', 'export-expected.c',
  dependencies: [libprim_dep, jansson_dep],
)

interop_python = find_program('python3')
interop_node = find_program('node', 'nodejs', required: false)
interop_blender = find_program('blender', required: false)
interop_godot = find_program('godot3-server', required: false)

# [take, ASF skeleton or ''] relative to the motion-capture folder: every source family.
interop_takes = [
  ['accad-female1/Female1_B19_WalkToPickUpBox.bvh', ''],
  ['accad-male1/Male1_B3_Walk.bvh', ''],
  ['cmu-daz/07_01.bvh', ''],
  ['cmu-daz/13_10.bvh', ''],
  ['hdm05-cut/HDM_bd_grabHighR_001_120.amc', 'hdm05-cut/HDM_bd.asf'],
  ['hdm05-cut/HDM_dg_depositFloorR_013_120.amc', 'hdm05-cut/HDM_dg.asf'],
]

interop_tools = {
  'three': interop_node,
  'blender': interop_blender,
}

# [test name, run-check.py arguments] of every take and tool, BVH then glTF.
interop_checks = []

foreach tool, program : interop_tools
  foreach t : interop_takes
    name = t[0].split('/')[-1].split('.')[0]
    args = [
      meson.current_source_dir() / 'run-check.py',
      '--tool', tool,
      '--program', program.found() ? program.full_path() : '',
      '--export', export_expected,
      '--source-root', meson.project_source_root(),
      '--out', meson.current_build_dir() / tool,
      '--take', t[0],
    ]
    if t[1] != ''
      args += ['--asf', t[1]]
    endif
    interop_checks += [['@0@-@1@'.format(tool, name), args]]
  endforeach
endforeach

# glTF: [name, take or 'synth', ASF skeleton or '']; the walk is `prim synth --distance 3`.
gltf_cases = [
  ['walk', 'synth', ''],
  ['Male1_B3_Walk', 'accad-male1/Male1_B3_Walk.bvh', ''],
  ['07_01', 'cmu-daz/07_01.bvh', ''],
  ['HDM_bd_grabHighR_001_120', 'hdm05-cut/HDM_bd_grabHighR_001_120.amc', 'hdm05-cut/HDM_bd.asf'],
]

gltf_tools = {
  'validator': interop_node,
  'three': interop_node,
  'blender': interop_blender,
  'godot': interop_godot,
}

foreach tool, program : gltf_tools
  foreach c : gltf_cases
    args = [
      meson.current_source_dir() / 'run-check.py',
      '--format', 'glb',
      '--tool', tool,
      '--program', program.found() ? program.full_path() : '',
      '--export', export_expected,
      '--source-root', meson.project_source_root(),
      '--out', meson.current_build_dir() / 'gltf-' + tool,
      '--prim', prim_exe,
    ]
    if c[1] == 'synth'
      args += ['--synth']
    else
      args += ['--take', c[1]]
    endif
    if c[2] != ''
      args += ['--asf', c[2]]
    endif
    interop_checks += [['gltf-@0@-@1@'.format(tool, c[0]), args]]
  endforeach
endforeach

foreach check : interop_checks
  test(check[0], interop_python,
    args: check[1],
    env: test_env,
    suite: ['integration', 'interop'],
    timeout: 300,
  )
endforeach

# The prim command's choice of format by the output's extension (.glb, .bvh; .gltf refused).
test('gltf-cli', interop_python,
  args: [files('cli-gltf.py'), prim_exe, meson.project_source_root(),
    meson.current_build_dir() / 'gltf-cli'],
  suite: ['integration', 'interop'],
  timeout: 60,
)
