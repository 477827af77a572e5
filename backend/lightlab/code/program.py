"""A scene as the complete C program (OpenGL 1.x, GLU, GLUT) that draws it.

The program is what a course's exercise would be: `init()` sets the state and every glLight and
glMaterial value, `display()` sets the projection, places each light where its frame says
(`eye`: with the modelview at the identity, before gluLookAt; `world`: after gluLookAt; `model`:
inside glPushMatrix with its own transform) and draws the objects in order, each inside its own
glPushMatrix with its transform and material. The shapes are the scene format's exact
tessellations, as loops over their formulas; inline and file meshes are arrays.

It builds two ways (the comment at its top says how): with GLUT into a window, or with
`-DLIGHTLAB_OFFSCREEN` into one frame through OSMesa, written as a binary PPM. Drawn by Mesa, its
frame is the `opengl` renderer's (renderers/opengl.py issues the same calls, through PyOpenGL).

The reader (reader.py) reads this program back into the same scene; the lab's helpers carry what
OpenGL has no call for (an object's name, a hidden object, the title) as their arguments.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass

from ..meshes import DEFAULT_LIBRARY, AssetLibrary, Mesh, build_mesh
from ..scene.model import (
    AssetMesh,
    CubeMesh,
    InlineMesh,
    Light,
    Material,
    MaterialBack,
    OrthoCamera,
    PlaneMesh,
    Rotate,
    Scale,
    Scene,
    SceneObject,
    SphereMesh,
    TorusMesh,
    Translate,
)
from .csource import Fold, Num, NumberSpan, Source, c_string, nums, vector

FACES = {"front": "GL_FRONT", "back": "GL_BACK", "front_and_back": "GL_FRONT_AND_BACK"}
MODES = {"emission": "GL_EMISSION", "ambient": "GL_AMBIENT", "diffuse": "GL_DIFFUSE",
         "specular": "GL_SPECULAR", "ambient_and_diffuse": "GL_AMBIENT_AND_DIFFUSE"}
CULL = {"back": "GL_BACK", "front": "GL_FRONT", "front_and_back": "GL_FRONT_AND_BACK"}
MATERIAL_COLORS = ("ambient", "diffuse", "specular", "emission")
ATTENUATION = (("constant_attenuation", "GL_CONSTANT_ATTENUATION"), ("linear_attenuation", "GL_LINEAR_ATTENUATION"),
               ("quadratic_attenuation", "GL_QUADRATIC_ATTENUATION"))
# glColorMaterial(GL_BACK, ...) is lit wrongly by Mesa 22.3; the program works around it as the
# opengl renderer does, unless compiled with this defined (the reader reads that branch)
NO_WORKAROUND = "LIGHTLAB_NO_MESA_WORKAROUND"


@dataclass(frozen=True)
class Program:
    """The C program of a scene: its text, where each scene number is in it, and what a listing may fold."""

    text: str
    numbers: list[NumberSpan]
    folds: list[Fold]


HEADER = """\
 * Written by Lighting Lab (`lightlab code`) from a lightlab-scene/1 file. It builds two ways:
 *
 *   cc scene.c -o scene -lglut -lGLU -lGL -lm
 *       a GLUT window that draws the scene;
 *   cc -DLIGHTLAB_OFFSCREEN scene.c -o scene -lOSMesa -lGLU -lm && ./scene out.ppm
 *       one frame drawn offscreen by Mesa (OSMesa), written as a binary PPM of the viewport's size.
 *
 * init() sets the pipeline's state and every glLight and glMaterial value; display() sets the
 * camera, places each light with the modelview of its frame, and draws the objects in order.
 */"""

# the lab's shapes, each written only where the scene uses it
SHAPES_INTRO = """\
/* ------------------------------------------------------------------ the lab's shapes
 * Each is the scene format's exact tessellation, drawn as GL_TRIANGLES in the format's order, so
 * that every renderer of the lab draws the very same vertices. The first argument is the object's
 * name; lab_hide() before a shape skips that one (an object with "visible": false). */
"""

SKIP = """\
static int lab_hidden = 0;

/* Every vertex is sent with a color, the current one unless the mesh has its own: Mesa 22.3's
   GL_COLOR_MATERIAL does not take a glColor that repeats the color already current, so a color set
   once before glBegin would not always reach the material (the opengl renderer sends a color
   array for the same reason). */
static GLdouble lab_color[4];

static void lab_begin(void) {
  glGetDoublev(GL_CURRENT_COLOR, lab_color);
  glBegin(GL_TRIANGLES);
}

/* whether this shape is skipped (and the next one drawn again) */
static int lab_skip(void) {
  int skip = lab_hidden;
  lab_hidden = 0;
  return skip;
}
"""

SHAPES = {
    "sphere": """\
static void lab_sphere_vertex(double radius, int slices, int stacks, int i, int j) {
  double phi = M_PI * i / stacks, theta = 2 * M_PI * j / slices;
  double n[3] = {sin(phi) * sin(theta), cos(phi), sin(phi) * cos(theta)};
  glColor4dv(lab_color);
  glNormal3dv(n);
  glVertex3d(radius * n[0], radius * n[1], radius * n[2]);
}

/* poles on the y axis: for each cell (a, b, d) unless at the top, then (d, b, c) unless at the bottom */
static void lab_sphere(const char *name, double radius, int slices, int stacks) {
  (void)name;
  if (lab_skip()) return;
  lab_begin();
  for (int i = 0; i < stacks; i++) {
    for (int j = 0; j < slices; j++) {
      if (i != 0) {
        lab_sphere_vertex(radius, slices, stacks, i, j);
        lab_sphere_vertex(radius, slices, stacks, i + 1, j);
        lab_sphere_vertex(radius, slices, stacks, i, j + 1);
      }
      if (i != stacks - 1) {
        lab_sphere_vertex(radius, slices, stacks, i, j + 1);
        lab_sphere_vertex(radius, slices, stacks, i + 1, j);
        lab_sphere_vertex(radius, slices, stacks, i + 1, j + 1);
      }
    }
  }
  glEnd();
}
""",
    "cube": """\
/* 4 corners a face, in units of size / 2, faces +x, -x, +y, -y, +z, -z; two triangles each */
static void lab_cube(const char *name, double size) {
  static const double corners[6][4][3] = {
    {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},
    {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}},
    {{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}},
    {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}},
    {{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},
    {{1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}},
  };
  static const double normals[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static const int order[6] = {0, 1, 2, 0, 2, 3};
  double h = size / 2;
  (void)name;
  if (lab_skip()) return;
  lab_begin();
  for (int f = 0; f < 6; f++) {
    for (int k = 0; k < 6; k++) {
      const double *p = corners[f][order[k]];
      glColor4dv(lab_color);
      glNormal3dv(normals[f]);
      glVertex3d(h * p[0], h * p[1], h * p[2]);
    }
  }
  glEnd();
}
""",
    "plane": """\
static void lab_plane_vertex(double width, double depth, int nx, int nz, int k, int i) {
  glColor4dv(lab_color);
  glNormal3d(0.0, 1.0, 0.0);
  glVertex3d(-width / 2 + width * i / nx, 0.0, -depth / 2 + depth * k / nz);
}

/* in the xz plane at y = 0, facing +y: for each cell (a, b, c) then (a, c, d) */
static void lab_plane(const char *name, double width, double depth, int nx, int nz) {
  (void)name;
  if (lab_skip()) return;
  lab_begin();
  for (int k = 0; k < nz; k++) {
    for (int i = 0; i < nx; i++) {
      lab_plane_vertex(width, depth, nx, nz, k, i);
      lab_plane_vertex(width, depth, nx, nz, k + 1, i);
      lab_plane_vertex(width, depth, nx, nz, k + 1, i + 1);
      lab_plane_vertex(width, depth, nx, nz, k, i);
      lab_plane_vertex(width, depth, nx, nz, k + 1, i + 1);
      lab_plane_vertex(width, depth, nx, nz, k, i + 1);
    }
  }
  glEnd();
}
""",
    "torus": """\
static void lab_torus_vertex(double major_radius, double minor_radius, int sides, int rings, int i, int j) {
  double u = 2 * M_PI * i / rings, v = 2 * M_PI * j / sides;
  double n[3] = {cos(v) * sin(u), sin(v), cos(v) * cos(u)};
  glColor4dv(lab_color);
  glNormal3dv(n);
  glVertex3d(major_radius * sin(u) + minor_radius * n[0], 0.0 + minor_radius * n[1],
             major_radius * cos(u) + minor_radius * n[2]);
}

/* around the y axis: for each cell (a, b, c) then (a, c, d) */
static void lab_torus(const char *name, double major_radius, double minor_radius, int sides, int rings) {
  (void)name;
  if (lab_skip()) return;
  lab_begin();
  for (int i = 0; i < rings; i++) {
    for (int j = 0; j < sides; j++) {
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i, j);
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i + 1, j);
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i + 1, j + 1);
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i, j);
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i + 1, j + 1);
      lab_torus_vertex(major_radius, minor_radius, sides, rings, i, j + 1);
    }
  }
  glEnd();
}
""",
    "mesh": """\
/* a mesh as arrays (typed into the scene, or a mesh file's: `asset` names it); colors may be NULL */
static void lab_mesh(const char *name, const char *asset, const GLdouble positions[][3], const GLdouble normals[][3],
                     const GLdouble colors[][4], const GLuint triangles[][3], int count) {
  (void)name;
  (void)asset;
  if (lab_skip()) return;
  lab_begin();
  for (int t = 0; t < count; t++) {
    for (int k = 0; k < 3; k++) {
      GLuint v = triangles[t][k];
      glColor4dv(colors != NULL ? colors[v] : lab_color);
      glNormal3dv(normals[v]);
      glVertex3dv(positions[v]);
    }
  }
  glEnd();
}""",
}

MAIN = """\
/* ------------------------------------------------------------------ offscreen or in a window */
#ifdef LIGHTLAB_OFFSCREEN
int main(int argc, char **argv) {
  static GLubyte pixels[HEIGHT][WIDTH][4];
  OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, DEPTH_BITS, 0, 0, NULL);
  (void)lab_title;
  (void)lab_description;
  if (argc != 2) {
    fprintf(stderr, "usage: %s OUT.ppm\\n", argv[0]);
    return 2;
  }
  if (context == NULL || !OSMesaMakeCurrent(context, pixels, GL_UNSIGNED_BYTE, WIDTH, HEIGHT)) {
    fprintf(stderr, "%s: no OSMesa context\\n", argv[0]);
    return 1;
  }
  init();
  display();
  glFinish();
  FILE *out = fopen(argv[1], "wb");
  if (out == NULL) {
    perror(argv[1]);
    return 1;
  }
  fprintf(out, "P6\\n%d %d\\n255\\n", WIDTH, HEIGHT);
  for (int y = HEIGHT - 1; y >= 0; y--) {  /* OSMesa's row 0 is the bottom; a PPM's is the top */
    for (int x = 0; x < WIDTH; x++) fwrite(pixels[y][x], 1, 3, out);
  }
  fclose(out);
  OSMesaDestroyContext(context);
  return 0;
}
#else
static void frame(void) {
  display();
  glFlush();
}

int main(int argc, char **argv) {
  (void)lab_description;
  glutInit(&argc, argv);
  glutInitDisplayMode(DISPLAY_MODE);
  glutInitWindowSize(WIDTH, HEIGHT);
  glutCreateWindow(lab_title[0] != '\\0' ? lab_title : "Lighting Lab");
  init();
  glutDisplayFunc(frame);
  glutMainLoop();
  return 0;
}
#endif
"""


def _comment_block(scene: Scene) -> list[str]:
    lines = ["/*"]
    lines.append(f" * {scene.title.replace('*/', '* /')}" if scene.title else " * A Lighting Lab scene")
    if scene.description:
        lines.append(" *")
        for paragraph in scene.description.replace("*/", "* /").split("\n"):
            wrapped = textwrap.wrap(paragraph, 96) or [""]
            lines.extend(f" * {w}".rstrip() for w in wrapped)
    lines.append(" *")
    lines.extend(HEADER.split("\n"))
    return lines


def _light_values(src: Source, i: int, light: Light) -> None:
    """Everything of GL_LIGHTi but its position and direction (those are placed in display())."""
    assert light.diffuse is not None and light.specular is not None  # filled in by the scene model
    p = f"lights.{i}"
    name = f"GL_LIGHT{i}"
    for key, pname in (("ambient", "GL_AMBIENT"), ("diffuse", "GL_DIFFUSE"), ("specular", "GL_SPECULAR")):
        src.add(f"glLightfv({name}, {pname}, ", *vector(getattr(light, key), f"{p}.{key}"), ");", indent=1)
    src.add(f"glLightf({name}, GL_SPOT_EXPONENT, ", Num(light.spot_exponent, f"{p}.spot_exponent"), ");", indent=1)
    src.add(f"glLightf({name}, GL_SPOT_CUTOFF, ", Num(light.spot_cutoff, f"{p}.spot_cutoff"), ");", indent=1)
    for key, pname in ATTENUATION:
        src.add(f"glLightf({name}, {pname}, ", Num(getattr(light, key), f"{p}.{key}"), ");", indent=1)
    src.add(f"{'glEnable' if light.enabled else 'glDisable'}({name});", indent=1)


def _place_light(src: Source, i: int, light: Light, indent: int) -> None:
    p = f"lights.{i}"
    src.add(f"glLightfv(GL_LIGHT{i}, GL_POSITION, ", *vector(light.position, f"{p}.position"), ");", indent=indent)
    src.add(f"glLightfv(GL_LIGHT{i}, GL_SPOT_DIRECTION, ", *vector(light.spot_direction, f"{p}.spot_direction"), ");",
            indent=indent)


def _transform(src: Source, ops: list[Translate | Rotate | Scale], path: str, indent: int) -> None:
    for j, op in enumerate(ops):
        if isinstance(op, Translate):
            src.add("glTranslatef(", *nums(op.translate, f"{path}.{j}.translate"), ");", indent=indent)
        elif isinstance(op, Rotate):
            src.add("glRotatef(", *nums(op.rotate, f"{path}.{j}.rotate"), ");", indent=indent)
        else:
            src.add("glScalef(", *nums(op.scale, f"{path}.{j}.scale"), ");", indent=indent)


def _material(src: Source, material: Material, back: MaterialBack | None, path: str) -> None:
    for key in MATERIAL_COLORS:
        src.add(f"glMaterialfv(GL_FRONT_AND_BACK, GL_{key.upper()}, ", *vector(getattr(material, key), f"{path}.{key}"),
                ");", indent=1)
    src.add("glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, ", Num(material.shininess, f"{path}.shininess"), ");",
            indent=1)
    if back is None:
        return
    for key in MATERIAL_COLORS:
        value = getattr(back, key)
        if value is not None:
            src.add(f"glMaterialfv(GL_BACK, GL_{key.upper()}, ", *vector(value, f"{path}.back.{key}"), ");", indent=1)
    if back.shininess is not None:
        src.add("glMaterialf(GL_BACK, GL_SHININESS, ", Num(back.shininess, f"{path}.back.shininess"), ");", indent=1)


def _mesh_arrays(src: Source, k: int, obj: SceneObject, mesh: Mesh) -> None:
    """The arrays of an inline or file mesh (folded in a listing)."""
    first = src.next_line
    what = f"the mesh file {obj.mesh.asset!r}" if isinstance(obj.mesh, AssetMesh) else "typed-in triangles"
    src.add(f"/* objects[{k}]: {what}, {mesh.vertex_count} vertices and {mesh.triangle_count} triangles */")
    columns = (("positions", "GLdouble", 3, mesh.positions), ("normals", "GLdouble", 3, mesh.normals),
               ("colors", "GLdouble", 4, mesh.colors))
    for name, ctype, width, rows in columns:
        if rows is None:
            continue
        src.add(f"static const {ctype} mesh{k}_{name}[][{width}] = {{")
        for row in rows.tolist():
            src.add("{", *nums(row, None), "},", indent=1)
        src.add("};")
    src.add(f"static const GLuint mesh{k}_triangles[][3] = {{")
    for tri in mesh.indices.tolist():
        src.add("{", *nums([int(t) for t in tri], None), "},", indent=1)
    src.add("};")
    src.fold(first, f"objects[{k}]'s arrays: {mesh.vertex_count} vertices, {mesh.triangle_count} triangles")


def _shape_call(obj: SceneObject, k: int) -> list[str | Num]:
    """The call that draws a primitive, with its parameters' paths."""
    mesh = obj.mesh
    p = f"objects.{k}.mesh"
    name = c_string(obj.name)
    if isinstance(mesh, SphereMesh):
        return [f"lab_sphere({name}, ", Num(mesh.radius, f"{p}.radius"), ", ", Num(mesh.slices, f"{p}.slices"), ", ",
                Num(mesh.stacks, f"{p}.stacks"), ");"]
    if isinstance(mesh, CubeMesh):
        return [f"lab_cube({name}, ", Num(mesh.size, f"{p}.size"), ");"]
    if isinstance(mesh, PlaneMesh):
        return [f"lab_plane({name}, ", Num(mesh.width, f"{p}.width"), ", ", Num(mesh.depth, f"{p}.depth"), ", ",
                Num(mesh.nx, f"{p}.nx"), ", ", Num(mesh.nz, f"{p}.nz"), ");"]
    assert isinstance(mesh, TorusMesh)
    return [f"lab_torus({name}, ", Num(mesh.major_radius, f"{p}.major_radius"), ", ",
            Num(mesh.minor_radius, f"{p}.minor_radius"), ", ", Num(mesh.sides, f"{p}.sides"), ", ",
            Num(mesh.rings, f"{p}.rings"), ");"]


def _back_only_color_material(scene: Scene) -> bool:
    """The opengl renderer's condition for its two-pass drawing (renderers/opengl.py `_back_only_color_material`)."""
    cm = scene.color_material
    return (cm is not None and cm.face == "back" and cm.mode != "emission" and scene.lighting
            and scene.light_model.two_side and scene.depth_test and scene.cull_face == "none")


def _object(src: Source, scene: Scene, k: int, obj: SceneObject, call: list[str | Num]) -> None:
    cm = scene.color_material
    label = f' "{obj.name}"' if obj.name else ""
    src.add(f"/* objects[{k}]{label}: modelview = view x its transform */", indent=1)
    src.add("glPushMatrix();", indent=1)
    _transform(src, obj.transform, f"objects.{k}.transform", indent=1)
    if cm is not None:
        src.add("glDisable(GL_COLOR_MATERIAL);  /* the material first, then glColor takes over its part */", indent=1)
    _material(src, obj.material, obj.material.back, f"objects.{k}.material")
    if cm is not None:
        src.add(f"glColorMaterial({FACES[cm.face]}, {MODES[cm.mode]});", indent=1)
        src.add("glEnable(GL_COLOR_MATERIAL);", indent=1)
    src.add("glColor4d(", *nums(obj.color, f"objects.{k}.color"), ");", indent=1)
    if not obj.visible:
        src.add('lab_hide();  /* "visible": false: this object is not drawn */', indent=1)
    if cm is not None and _back_only_color_material(scene):
        src.add(f"#ifndef {NO_WORKAROUND}")
        src.add("/* Mesa 22.3 lights back faces wrongly under glColorMaterial(GL_BACK, ...): the front faces with",
                indent=1)
        src.add("   the plain material, then the back faces with the color tracking both sides (the same picture) */",
                indent=1)
        if not obj.visible:
            src.add("lab_hide();", indent=1)
        src.add("glEnable(GL_CULL_FACE);", indent=1)
        src.add("glCullFace(GL_BACK);", indent=1)
        src.add("glDisable(GL_COLOR_MATERIAL);", indent=1)
        src.add(*call, indent=1)
        src.add("glCullFace(GL_FRONT);", indent=1)
        src.add(f"glColorMaterial(GL_FRONT_AND_BACK, {MODES[cm.mode]});", indent=1)
        src.add("glEnable(GL_COLOR_MATERIAL);", indent=1)
        src.add(*call, indent=1)
        src.add("glDisable(GL_CULL_FACE);", indent=1)
        src.add("#else")
        src.add(*call, indent=1)
        src.add("#endif")
    else:
        src.add(*call, indent=1)
    src.add("glPopMatrix();", indent=1)


def write_program(scene: Scene, assets: AssetLibrary = DEFAULT_LIBRARY) -> Program:
    """The C program that draws `scene` (its meshes resolved with `assets`)."""
    src = Source()
    width, height = scene.viewport.width, scene.viewport.height
    for line in _comment_block(scene):
        src.add(line)
    src.add("#include <math.h>")
    src.add("#include <stdio.h>")
    src.add("#include <stdlib.h>")
    src.add("#ifdef LIGHTLAB_OFFSCREEN")
    src.add("#include <GL/osmesa.h>")
    src.add("#else")
    src.add("#include <GL/glut.h>")
    src.add("#endif")
    src.add("#include <GL/glu.h>")
    src.add("#ifndef M_PI")
    src.add("#define M_PI 3.14159265358979323846  /* not in strict C99's math.h */")
    src.add("#endif")
    src.blank()
    src.add("#define WIDTH ", Num(width, "viewport.width"))
    src.add("#define HEIGHT ", Num(height, "viewport.height"))
    src.add(f"#define DEPTH_BITS {24 if scene.depth_test else 0}  /* a depth buffer only with GL_DEPTH_TEST */")
    src.add(f"#define DISPLAY_MODE (GLUT_SINGLE | GLUT_RGB{' | GLUT_DEPTH' if scene.depth_test else ''})")
    src.blank()
    src.add(f"static const char lab_title[] = {c_string(scene.title)};")
    src.add(f"static const char lab_description[] = {c_string(scene.description)};")
    if scene.per_fragment_lighting:
        src.add("/* the lab's own extension, not OpenGL: the lab lights this scene per pixel; this program, as")
        src.add("   OpenGL 1.x does, per vertex */")
        src.add("static const int lab_per_fragment_lighting = 1;")
    src.blank()
    shapes_first = src.next_line
    src.lines.extend(SHAPES_INTRO.split("\n"))
    if scene.objects:
        src.lines.extend(SKIP.split("\n"))
    if not all(o.visible for o in scene.objects):
        src.blank()
        src.add("static void lab_hide(void) { lab_hidden = 1; }")
    used = {o.mesh.primitive if isinstance(o.mesh, (SphereMesh, CubeMesh, PlaneMesh, TorusMesh)) else "mesh"
            for o in scene.objects}
    for shape, text in SHAPES.items():
        if shape in used:
            src.blank()
            src.lines.extend(text.split("\n"))
    if scene.objects:
        names = ", ".join(f"lab_{shape}" for shape in SHAPES if shape in used)
        src.fold(shapes_first, f"the lab's shapes ({names}): the scene format's tessellations, as loops")
    src.blank()

    draws: list[list[str | Num]] = []
    for k, obj in enumerate(scene.objects):
        if isinstance(obj.mesh, (AssetMesh, InlineMesh)):
            mesh = build_mesh(obj.mesh, assets, f"objects[{k}].mesh")
            _mesh_arrays(src, k, obj, mesh)
            src.blank()
            asset = c_string(obj.mesh.asset) if isinstance(obj.mesh, AssetMesh) else "NULL"
            colors = f"mesh{k}_colors" if mesh.colors is not None else "NULL"
            draws.append([f"lab_mesh({c_string(obj.name)}, {asset}, mesh{k}_positions, mesh{k}_normals, {colors}, "
                          f"mesh{k}_triangles, ", Num(mesh.triangle_count), ");"])
        else:
            draws.append(_shape_call(obj, k))

    src.add("/* ------------------------------------------------------------------ the state and the lights */")
    src.add("static void init(void) {")
    src.add("glClearColor(", *nums(scene.clear_color, "clear_color"), ");", indent=1)
    if scene.depth_test:
        src.add("glEnable(GL_DEPTH_TEST);  /* the z-buffer: keep the nearest fragment */", indent=1)
        src.add("glDepthFunc(GL_LESS);", indent=1)
        src.add("glClearDepth(1.0);", indent=1)
    else:
        src.add("glDisable(GL_DEPTH_TEST);  /* no z-buffer: later triangles paint over earlier ones */", indent=1)
    src.add(f"glShadeModel({'GL_FLAT' if scene.shade_model == 'flat' else 'GL_SMOOTH'});", indent=1)
    src.add(f"glFrontFace({'GL_CW' if scene.front_face == 'cw' else 'GL_CCW'});", indent=1)
    if scene.cull_face == "none":
        src.add("glDisable(GL_CULL_FACE);", indent=1)
    else:
        src.add("glEnable(GL_CULL_FACE);", indent=1)
        src.add(f"glCullFace({CULL[scene.cull_face]});", indent=1)
    src.add(f"{'glEnable' if scene.lighting else 'glDisable'}(GL_LIGHTING);", indent=1)
    src.add(f"{'glEnable' if scene.normalize else 'glDisable'}(GL_NORMALIZE);", indent=1)
    src.add(f"{'glEnable' if scene.rescale_normal else 'glDisable'}(GL_RESCALE_NORMAL);", indent=1)
    lm = scene.light_model
    src.add("glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ", *vector(lm.ambient, "light_model.ambient"), ");", indent=1)
    src.add(f"glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {'GL_TRUE' if lm.local_viewer else 'GL_FALSE'});", indent=1)
    src.add(f"glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {'GL_TRUE' if lm.two_side else 'GL_FALSE'});", indent=1)
    control = "GL_SEPARATE_SPECULAR_COLOR" if lm.color_control == "separate_specular_color" else "GL_SINGLE_COLOR"
    src.add(f"glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {control});", indent=1)
    for i, light in enumerate(scene.lights):
        src.add(f"/* GL_LIGHT{i} */", indent=1)
        _light_values(src, i, light)
    src.add("}")
    src.blank()

    src.add("/* ------------------------------------------------------------------ one frame */")
    src.add("static void display(void) {")
    src.add("glViewport(0, 0, WIDTH, HEIGHT);", indent=1)
    src.add(f"glClear({'GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT' if scene.depth_test else 'GL_COLOR_BUFFER_BIT'});",
            indent=1)
    src.add("glMatrixMode(GL_PROJECTION);", indent=1)
    src.add("glLoadIdentity();", indent=1)
    cam = scene.camera
    if isinstance(cam, OrthoCamera):
        src.add("glOrtho(", Num(cam.left, "camera.left"), ", ", Num(cam.right, "camera.right"), ", ",
                Num(cam.bottom, "camera.bottom"), ", ", Num(cam.top, "camera.top"), ", ", Num(cam.near, "camera.near"),
                ", ", Num(cam.far, "camera.far"), ");", indent=1)
    else:
        src.add("gluPerspective(", Num(cam.fovy, "camera.fovy"), ", (double)WIDTH / HEIGHT, ",
                Num(cam.near, "camera.near"), ", ", Num(cam.far, "camera.far"), ");", indent=1)
    src.add("glMatrixMode(GL_MODELVIEW);", indent=1)
    src.add("glLoadIdentity();", indent=1)
    eye_lights = [(i, light) for i, light in enumerate(scene.lights) if light.frame == "eye"]
    for i, light in eye_lights:
        src.add(f"/* GL_LIGHT{i} in the eye frame: placed with the modelview at the identity, it moves with you */",
                indent=1)
        _place_light(src, i, light, indent=1)
    src.add("gluLookAt(", *nums(cam.eye, "camera.eye"), ",", indent=1)
    src.add("          ", *nums(cam.center, "camera.center"), ",", indent=1)
    src.add("          ", *nums(cam.up, "camera.up"), ");", indent=1)
    for i, light in enumerate(scene.lights):
        if light.frame == "world":
            src.add(f"/* GL_LIGHT{i} in the world frame: placed after gluLookAt, it stays in the scene */", indent=1)
            _place_light(src, i, light, indent=1)
        elif light.frame == "model":
            src.add(f"/* GL_LIGHT{i} in the model frame: placed with its own transform, it moves with it */", indent=1)
            src.add("glPushMatrix();", indent=1)
            _transform(src, light.transform, f"lights.{i}.transform", indent=1)
            _place_light(src, i, light, indent=1)
            src.add("glPopMatrix();", indent=1)
    for k, (obj, call) in enumerate(zip(scene.objects, draws, strict=True)):
        _object(src, scene, k, obj, call)
    src.add("}")
    src.blank()
    src.lines.extend(MAIN.rstrip("\n").split("\n"))
    return Program(text=src.text(), numbers=src.numbers, folds=src.folds)
