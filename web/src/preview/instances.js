// SPDX-License-Identifier: MIT
//
// The instanced meshes of the page hold moving things (bodies, shadows, footprints, goal dots),
// redrawn every frame: dynamic matrices, no frustum culling (bounds computed once would not
// follow the instances), and replaced by a larger one when their count outgrows them.
import { DynamicDrawUsage, InstancedMesh } from 'three';

// A new empty mesh of `capacity` instances added to the scene, in place of `old` (or null).
export function replaceInstances(scene, old, geometry, material, capacity) {
  if (old) {
    scene.remove(old);
    old.dispose();
  }
  const mesh = new InstancedMesh(geometry, material, capacity);
  mesh.instanceMatrix.setUsage(DynamicDrawUsage);
  mesh.frustumCulled = false;
  mesh.count = 0;
  scene.add(mesh);
  return mesh;
}
