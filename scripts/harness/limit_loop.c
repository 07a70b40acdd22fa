/* The speed limit of the Gouraud bake: OpenGL's lighting equation for attenuated point
 * lights, Blinn-Phong, infinite viewer, single colour, clamped, in float32, as a compiled
 * loop vectorized over the points and spread over all cores (OpenMP). It is a ruler for
 * scripts/bench.py, never shipped: scripts/harness/limit.py builds it at run time and
 * calls it through ctypes on numpy's arrays; tests/project/test_limit_loop.py holds it to the
 * float64 reference.
 *
 * The points come as numpy gives them (N x 3 positions, N x 3 unit normals, interleaved);
 * each thread takes chunks of CHUNK points, lays a chunk out by component, then adds the
 * lights one by one over the whole chunk (the loop the compiler vectorizes), and writes
 * the clamped colour (N x 3).
 *
 * No -ffast-math: the arithmetic is IEEE float32 in the order written (sqrtf and division
 * are correctly rounded, vectorized or not; a multiply and an add may be fused, rounded
 * once). The one function libm cannot vectorize here,
 * the specular power, is exp(s ln x) from the float32 polynomials of Cephes' expf and logf
 * (about 2 ulp each), so that the loop stays vectorized.
 */

#include <math.h>
#include <stdint.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define CHUNK 512
/* Per light: position (3), k_c, k_l, k_q, then the folded products k_a I_a (3),
 * k_d I_d (3), k_s I_s (3). */
#define LIGHT_FLOATS 15
/* max and min as maxps/minps compute them (fmaxf's NaN rule keeps a loop scalar); the
 * inputs are finite. */
#define MAX(a, b) ((a) > (b) ? (a) : (b))
#define MIN(a, b) ((a) < (b) ? (a) : (b))

static inline float bits_float(int32_t i) { float f; memcpy(&f, &i, 4); return f; }
static inline int32_t float_bits(float f) { int32_t i; memcpy(&i, &f, 4); return i; }

/* ln x for x > 0 (Cephes logf); callers select 0 for x <= 0. */
static inline float log_f(float x) {
    int32_t ix = float_bits(x);
    float e = (float)(((ix >> 23) & 0xff) - 126);
    float m = bits_float((ix & 0x007fffff) | 0x3f000000); /* [0.5, 1) */
    int small = m < 0.707106781186547524f;
    e = small ? e - 1.0f : e;
    m = small ? m + m : m;
    float f = m - 1.0f;
    float z = f * f;
    float y = 7.0376836292e-2f;
    y = y * f - 1.1514610310e-1f;
    y = y * f + 1.1676998740e-1f;
    y = y * f - 1.2420140846e-1f;
    y = y * f + 1.4249322787e-1f;
    y = y * f - 1.6668057665e-1f;
    y = y * f + 2.0000714765e-1f;
    y = y * f - 2.4999993993e-1f;
    y = y * f + 3.3333331174e-1f;
    y = y * f * z;
    y += -2.12194440e-4f * e;
    y += -0.5f * z;
    return f + y + 0.693359375f * e;
}

/* e^x (Cephes expf); 0 below -87 (where float32 turns denormal). */
static inline float exp_f(float x) {
    int under = x < -87.0f;
    x = x > 88.0f ? 88.0f : (under ? 0.0f : x);
    float k = floorf(x * 1.44269504088896341f + 0.5f);
    x = x - k * 0.693359375f;
    x = x - k * -2.12194440e-4f;
    float z = x * x;
    float y = 1.9875691500e-4f;
    y = y * x + 1.3981999507e-3f;
    y = y * x + 8.3334519073e-3f;
    y = y * x + 4.1665795894e-2f;
    y = y * x + 1.6666665459e-1f;
    y = y * x + 5.0000001201e-1f;
    y = y * z + x + 1.0f;
    float r = y * bits_float(((int32_t)k + 127) << 23);
    return under ? 0.0f : r;
}

/* The lit, clamped colours of n_points points under n_lights attenuated point lights.
 * base: e_m + a_m a_scene (RGB); eye: the unit view vector (the camera's +Z);
 * shininess > 0. threads <= 0: OpenMP's default (every core); without OpenMP, one. */
void limit_light(int64_t n_points, const float *restrict position,
                 const float *restrict normal, float *restrict out, int n_lights,
                 const float *restrict lights, const float *restrict base,
                 const float *restrict eye, float shininess, int threads) {
    int64_t n_chunks = (n_points + CHUNK - 1) / CHUNK;
#ifdef _OPENMP
    int team = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(static) num_threads(team)
#else
    (void)threads;
#endif
    for (int64_t c = 0; c < n_chunks; c++) {
        float px[CHUNK], py[CHUNK], pz[CHUNK], nx[CHUNK], ny[CHUNK], nz[CHUNK];
        float r[CHUNK], g[CHUNK], b[CHUNK];
        int64_t start = c * CHUNK;
        int m = (int)(n_points - start < CHUNK ? n_points - start : CHUNK);
        const float *p = position + 3 * start, *q = normal + 3 * start;
        for (int i = 0; i < m; i++) {
            px[i] = p[3 * i]; py[i] = p[3 * i + 1]; pz[i] = p[3 * i + 2];
            nx[i] = q[3 * i]; ny[i] = q[3 * i + 1]; nz[i] = q[3 * i + 2];
            r[i] = base[0]; g[i] = base[1]; b[i] = base[2];
        }
        const float vx = eye[0], vy = eye[1], vz = eye[2];
        for (int k = 0; k < n_lights; k++) {
            const float *L = lights + LIGHT_FLOATS * k;
            const float lx = L[0], ly = L[1], lz = L[2], kc = L[3], kl = L[4], kq = L[5];
            const float ar = L[6], ag = L[7], ab = L[8], dr = L[9], dg = L[10], db = L[11];
            const float sr = L[12], sg = L[13], sb = L[14];
#pragma omp simd
            for (int i = 0; i < m; i++) {
                float dx = lx - px[i], dy = ly - py[i], dz = lz - pz[i];
                float dist = sqrtf(dx * dx + dy * dy + dz * dz);
                float inv = 1.0f / MAX(dist, 1e-18f);
                dx *= inv; dy *= inv; dz *= inv;
                float den = kc + kl * dist + kq * dist * dist;
                float att = 1.0f / MAX(den, 1e-30f);
                float nl = nx[i] * dx + ny[i] * dy + nz[i] * dz;
                float diffuse = MAX(nl, 0.0f);
                float hx = dx + vx, hy = dy + vy, hz = dz + vz;
                float hl = sqrtf(hx * hx + hy * hy + hz * hz);
                float hinv = hl > 0.0f ? 1.0f / hl : 0.0f;
                hx *= hinv; hy *= hinv; hz *= hinv;
                float nh = nx[i] * hx + ny[i] * hy + nz[i] * hz;
                float power = exp_f(shininess * log_f(nh > 0.0f ? nh : 1.0f));
                float spec = (nl > 0.0f) & (nh > 0.0f) ? power : 0.0f;
                r[i] += att * (ar + diffuse * dr + spec * sr);
                g[i] += att * (ag + diffuse * dg + spec * sg);
                b[i] += att * (ab + diffuse * db + spec * sb);
            }
        }
        float *o = out + 3 * start;
        for (int i = 0; i < m; i++) {
            o[3 * i] = MIN(MAX(r[i], 0.0f), 1.0f);
            o[3 * i + 1] = MIN(MAX(g[i], 0.0f), 1.0f);
            o[3 * i + 2] = MIN(MAX(b[i], 0.0f), 1.0f);
        }
    }
}
