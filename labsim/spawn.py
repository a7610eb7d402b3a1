"""A world's static objects as PyBullet bodies: URDF objects loaded, primitives with textured meshes."""
from __future__ import annotations

from pathlib import Path

from labsim.bullet import p

from labsim.meshes import box_mesh, cylinder_mesh
from labsim.world import ObjectSpec, WorldSpec


def spawn_world(spec: WorldSpec, client: int) -> dict[str, int]:
    """Create every static object of ``spec`` in a PyBullet client; return body ids by object name."""
    textures: dict[Path, int] = {}
    bodies = {}
    for obj in spec.objects:
        if obj.kind == "urdf":
            body = p.loadURDF(str(obj.path), obj.position.tolist(), p.getQuaternionFromEuler(obj.rpy.tolist()),
                              useFixedBase=True, globalScaling=obj.scale, physicsClientId=client)
            links = range(-1, p.getNumJoints(body, physicsClientId=client))
        else:
            body = _create_primitive(client, obj)
            links = [-1]
        for link in links:
            if obj.texture is not None:
                if obj.texture not in textures:
                    textures[obj.texture] = p.loadTexture(str(obj.texture), physicsClientId=client)
                p.changeVisualShape(body, link, textureUniqueId=textures[obj.texture], physicsClientId=client)
            if obj.color is not None:
                p.changeVisualShape(body, link, rgbaColor=list(obj.color), physicsClientId=client)
        bodies[obj.name] = body
    return bodies


def _create_primitive(client: int, obj: ObjectSpec) -> int:
    """A static box or cylinder whose visual mesh repeats its texture every texture_scale_m."""
    if obj.kind == "box":
        collision = p.createCollisionShape(p.GEOM_BOX, halfExtents=(obj.size / 2).tolist(), physicsClientId=client)
        vertices, indices, uvs, normals = box_mesh(obj.size, obj.texture_scale_m)
    else:
        collision = p.createCollisionShape(p.GEOM_CYLINDER, radius=obj.size[0], height=obj.size[2],
                                           physicsClientId=client)
        vertices, indices, uvs, normals = cylinder_mesh(obj.size[0], obj.size[2], obj.texture_scale_m)
    visual = p.createVisualShape(p.GEOM_MESH, vertices=vertices.tolist(), indices=indices.ravel().tolist(),
                                 uvs=uvs.tolist(), normals=normals.tolist(), physicsClientId=client)
    return p.createMultiBody(0.0, collision, visual, obj.position.tolist(),
                             p.getQuaternionFromEuler(obj.rpy.tolist()), physicsClientId=client)
