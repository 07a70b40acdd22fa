/* Test harness: runs a C form exported by Classic Shading in real OpenGL (EGL surfaceless,
 * Mesa), draws the meshes in a geometry file and writes the float framebuffer.
 *
 *   cc harness.c state.c -lEGL -lGL -o harness && ./harness geometry.bin out.raw W H
 *
 * geometry.bin: int32 objects; per object: int32 name length, name bytes, float32 model[16]
 * (column-major), int32 groups; per group: int32 name length, name bytes, int32 vertices,
 * float32 positions[3n], float32 normals[3n], int32 flags (1: texture coordinates follow,
 * float32 uv[2n]; 2: colours follow, float32 rgba[4n]). out.raw: H rows (top first) of W
 * RGBA float32 pixels.
 */
#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void classic_shading_lighting(void);
void classic_shading_front_face(const GLfloat model[16]);
int classic_shading_material(const char *name);
int classic_shading_object(const char *name);
extern const GLfloat classic_shading_projection_matrix[16];
extern const GLfloat classic_shading_view_matrix[16];

static void die(const char *what) { fprintf(stderr, "harness: %s\n", what); exit(1); }

static int read_i32(FILE *f) { int v; if (fread(&v, 4, 1, f) != 1) die("short file"); return v; }

static void read_name(FILE *f, char name[256])
{
    int len = read_i32(f);
    if (len < 0 || len > 255 || fread(name, 1, (size_t)len, f) != (size_t)len) die("name");
    name[len] = 0;
}

static float *read_floats(FILE *f, size_t n, const char *what)
{
    float *v = malloc(sizeof(float) * (n ? n : 1));
    if (!v || fread(v, 4, n, f) != n) die(what);
    return v;
}

int main(int argc, char **argv)
{
    if (argc != 5) die("usage: harness geometry.bin out.raw W H");
    int w = atoi(argv[3]), h = atoi(argv[4]);
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!get_display) die("no eglGetPlatformDisplayEXT");
    EGLDisplay dpy = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (!eglInitialize(dpy, NULL, NULL)) die("eglInitialize");
    if (!eglBindAPI(EGL_OPENGL_API)) die("eglBindAPI");
    EGLint cfg_attr[] = {EGL_SURFACE_TYPE, 0, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg; EGLint n = 0;
    if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) || n < 1) {
        cfg = NULL;  /* EGL_KHR_no_config_context */
    }
    EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, NULL);
    if (ctx == EGL_NO_CONTEXT) die("eglCreateContext");
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) die("eglMakeCurrent");

    GLuint fbo, color, depth;
    glGenFramebuffers(1, &fbo); glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color); glBindRenderbuffer(GL_RENDERBUFFER, color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    glGenRenderbuffers(1, &depth); glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) die("fbo");
    glViewport(0, 0, w, h);
    glClearColor(0, 0, 0, 0); glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST); glDepthFunc(GL_LESS); glDisable(GL_DITHER);

    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(classic_shading_projection_matrix);
    classic_shading_lighting();
    int eye_frame = 0;
    {   /* in the eye frame the lighting leaves the identity: geometry needs the view */
        GLfloat mv[16]; glGetFloatv(GL_MODELVIEW_MATRIX, mv);
        eye_frame = memcmp(mv, classic_shading_view_matrix, sizeof mv) != 0;
        if (eye_frame) glLoadMatrixf(classic_shading_view_matrix);
    }

    FILE *f = fopen(argv[1], "rb");
    if (!f) die("cannot open geometry");
    int objects = read_i32(f);
    glEnableClientState(GL_VERTEX_ARRAY); glEnableClientState(GL_NORMAL_ARRAY);
    for (int o = 0; o < objects; ++o) {
        GLfloat model[16];
        char object[256];
        read_name(f, object);
        if (fread(model, 4, 16, f) != 16) die("short model");
        glPushMatrix(); glMultMatrixf(model); classic_shading_front_face(model);
        classic_shading_object(object);  /* the lights that reach it */
        int groups = read_i32(f);
        for (int g = 0; g < groups; ++g) {
            char name[256];
            read_name(f, name);
            int nv = read_i32(f);
            if (nv < 0) die("vertices");
            float *pos = read_floats(f, 3 * (size_t)nv, "positions");
            float *nrm = read_floats(f, 3 * (size_t)nv, "normals");
            int flags = read_i32(f);
            float *uv = (flags & 1) ? read_floats(f, 2 * (size_t)nv, "uv") : NULL;
            float *rgba = (flags & 2) ? read_floats(f, 4 * (size_t)nv, "colours") : NULL;
            if (!classic_shading_material(name)) die("unknown material");
            glVertexPointer(3, GL_FLOAT, 0, pos); glNormalPointer(GL_FLOAT, 0, nrm);
            if (uv) { glEnableClientState(GL_TEXTURE_COORD_ARRAY);
                      glTexCoordPointer(2, GL_FLOAT, 0, uv); }
            if (rgba) { glEnableClientState(GL_COLOR_ARRAY); glColorPointer(4, GL_FLOAT, 0, rgba); }
            glDrawArrays(GL_TRIANGLES, 0, nv);
            glDisableClientState(GL_TEXTURE_COORD_ARRAY); glDisableClientState(GL_COLOR_ARRAY);
            free(pos); free(nrm); free(uv); free(rgba);
        }
        glPopMatrix();
    }
    fclose(f);
    if (glGetError() != GL_NO_ERROR) die("GL error");
    float *px = malloc(sizeof(float) * 4 * (size_t)w * (size_t)h);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, px);
    FILE *out = fopen(argv[2], "wb");
    if (!out) die("cannot write");
    for (int y = h - 1; y >= 0; --y) fwrite(px + (size_t)y * w * 4, 4, (size_t)w * 4, out);
    fclose(out);
    (void)eye_frame;
    return 0;
}
