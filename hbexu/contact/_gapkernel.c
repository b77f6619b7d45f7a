/* Every contact pair's gap bound in one call: the compiled path of hbexu.contact.pairs.PairContacts.gaps_m.
 *
 * Between two step chunks the pair switching needs the gap of each of a few thousand sphere-triangle and
 * sphere-sphere pairs. In numpy that is some thirty small array operations (about 90 us a chunk, a tenth of
 * a run to rest); here it is one pass over the same tables with the same formulas:
 *
 *   node rotation     R = cos(t) I + sin(t) [k]x + (1 - cos(t)) k k^T   (Rodrigues, t = |v|, k = v / t)
 *   sphere centre     c = p + R c_local                                  (global frame)
 *   triangle bound    sqrt(plane^2 + max(0, farthest edge)^2) - radius    (in the frame of the triangles' body)
 *   sphere pair       |c_a - c_b| - touching distance
 *
 * It takes plain C-contiguous float64 / int64 buffers (numpy arrays), so it needs neither numpy's headers
 * nor Python objects inside the loops. The numpy path stays the reference the tests compare this with.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    Py_buffer view;
    int held;
} Buffer;

/* a C-contiguous float64 (or int64) buffer; the error names the argument */
static int get_buffer(PyObject *object, Buffer *buffer, int integer, int writable, const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(object, &buffer->view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "gaps: %s must be a C-contiguous%s array", name, writable ? " writable" : "");
        return -1;
    }
    buffer->held = 1;
    const char *format = buffer->view.format ? buffer->view.format : "B";
    int ok = integer ? (strcmp(format, "l") == 0 || strcmp(format, "q") == 0) && buffer->view.itemsize == 8
                     : strcmp(format, "d") == 0;
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "gaps: %s must be a %s array, got format %s", name,
                     integer ? "int64" : "float64", format);
        return -1;
    }
    return 0;
}

static Py_ssize_t count(const Buffer *buffer) { return buffer->view.len / buffer->view.itemsize; }

/* rotation matrix (row-major 3 x 3) of a rotation vector, in the order of hbexu.rotations */
static void rotation_matrix(const double *v, double *m) {
    double angle = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double scale = angle > 0.0 ? angle : 1.0;
    double k[3] = {v[0] / scale, v[1] / scale, v[2] / scale};
    double c = cos(angle), s = sin(angle);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) m[3 * i + j] = k[i] * ((1.0 - c) * k[j]);
    for (int i = 0; i < 3; i++) m[4 * i] += c;
    double x = s * k[0], y = s * k[1], z = s * k[2];
    m[1] -= z; m[3] += z;
    m[2] += y; m[6] -= y;
    m[5] -= x; m[7] += x;
}

enum {
    Q, SPHERE_ROWS, LOCAL, BODY_ROWS, TRIANGLE_START, NORMALS, PLANE_OFFSETS, OUTWARD, EDGE_OFFSETS, ST_FLAT,
    ST_RADIUS, SS_A, SS_B, SS_ROW, SS_TOUCH, SCRATCH, OUT, ARGUMENTS
};
static const char *NAMES[ARGUMENTS] = {
    "q", "sphere_rows", "local", "body_rows", "triangle_start", "normals", "plane_offsets", "outward",
    "edge_offsets", "st_flat", "st_radius", "ss_a", "ss_b", "ss_row", "ss_touch", "scratch", "out"};
static const int INTEGER[ARGUMENTS] = {0, 1, 0, 1, 1, 0, 0, 0, 0, 1, 0, 1, 1, 1, 0, 0, 0};

static PyObject *gaps(PyObject *self, PyObject *args) {
    (void)self;
    if (PyTuple_GET_SIZE(args) != ARGUMENTS) {
        PyErr_Format(PyExc_TypeError, "gaps takes %d arrays, got %zd", ARGUMENTS, PyTuple_GET_SIZE(args));
        return NULL;
    }
    Buffer b[ARGUMENTS];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    for (int i = 0; i < ARGUMENTS; i++)
        if (get_buffer(PyTuple_GET_ITEM(args, i), &b[i], INTEGER[i], i == SCRATCH || i == OUT, NAMES[i]) < 0) goto done;

    const double *q = b[Q].view.buf, *local = b[LOCAL].view.buf, *normals = b[NORMALS].view.buf;
    const double *plane_offsets = b[PLANE_OFFSETS].view.buf, *outward = b[OUTWARD].view.buf;
    const double *edge_offsets = b[EDGE_OFFSETS].view.buf, *st_radius = b[ST_RADIUS].view.buf;
    const double *ss_touch = b[SS_TOUCH].view.buf;
    const int64_t *sphere_rows = b[SPHERE_ROWS].view.buf, *body_rows = b[BODY_ROWS].view.buf;
    const int64_t *triangle_start = b[TRIANGLE_START].view.buf, *st_flat = b[ST_FLAT].view.buf;
    const int64_t *ss_a = b[SS_A].view.buf, *ss_b = b[SS_B].view.buf, *ss_row = b[SS_ROW].view.buf;
    double *scratch = b[SCRATCH].view.buf, *out = b[OUT].view.buf;
    Py_ssize_t nodes = count(&b[Q]) / 6, spheres = count(&b[SPHERE_ROWS]), bodies = count(&b[BODY_ROWS]);
    Py_ssize_t triangles = count(&b[PLANE_OFFSETS]), distances = count(&b[SS_A]);
    Py_ssize_t st = count(&b[ST_FLAT]), ss = count(&b[SS_ROW]);
    Py_ssize_t needed = 9 * nodes + 3 * spheres + spheres * triangles + distances;
    if (count(&b[Q]) != 6 * nodes || count(&b[LOCAL]) != 3 * spheres || count(&b[TRIANGLE_START]) != bodies + 1 ||
        count(&b[NORMALS]) != 3 * triangles || count(&b[OUTWARD]) != 9 * triangles ||
        count(&b[EDGE_OFFSETS]) != 3 * triangles || count(&b[ST_RADIUS]) != st || count(&b[SS_B]) != distances ||
        count(&b[SS_TOUCH]) != ss || count(&b[SCRATCH]) < needed || count(&b[OUT]) != st + ss ||
        ((const int64_t *)b[TRIANGLE_START].view.buf)[bodies] != triangles) {
        PyErr_SetString(PyExc_ValueError, "gaps: the arrays' sizes do not match (see PairContacts.gaps_m)");
        goto done;
    }
    for (Py_ssize_t i = 0; i < spheres; i++)
        if (sphere_rows[i] < 0 || sphere_rows[i] >= nodes) {
            PyErr_Format(PyExc_IndexError, "gaps: sphere_rows[%zd] = %lld is not a node row", i,
                         (long long)sphere_rows[i]);
            goto done;
        }
    for (Py_ssize_t i = 0; i < bodies; i++)
        if (body_rows[i] >= nodes || triangle_start[i] > triangle_start[i + 1]) {
            PyErr_Format(PyExc_IndexError, "gaps: body %zd's row or triangles are out of range", i);
            goto done;
        }
    for (Py_ssize_t p = 0; p < st; p++)
        if (st_flat[p] < 0 || st_flat[p] >= spheres * triangles) {
            PyErr_Format(PyExc_IndexError, "gaps: st_flat[%zd] is out of the table", p);
            goto done;
        }
    for (Py_ssize_t d = 0; d < distances; d++)
        if (ss_a[d] < 0 || ss_a[d] >= spheres || ss_b[d] < 0 || ss_b[d] >= spheres) {
            PyErr_Format(PyExc_IndexError, "gaps: sphere pair %zd is out of range", d);
            goto done;
        }
    for (Py_ssize_t p = 0; p < ss; p++)
        if (ss_row[p] < 0 || ss_row[p] >= distances) {
            PyErr_Format(PyExc_IndexError, "gaps: ss_row[%zd] is out of range", p);
            goto done;
        }

    double *rotations = scratch, *centres = rotations + 9 * nodes, *table = centres + 3 * spheres;
    double *distance = table + spheres * triangles;
    for (Py_ssize_t n = 0; n < nodes; n++) rotation_matrix(q + 6 * n + 3, rotations + 9 * n);
    for (Py_ssize_t s = 0; s < spheres; s++) {
        const double *p = q + 6 * sphere_rows[s], *r = rotations + 9 * sphere_rows[s], *l = local + 3 * s;
        for (int i = 0; i < 3; i++) centres[3 * s + i] = p[i] + (r[3 * i] * l[0] + r[3 * i + 1] * l[1] + r[3 * i + 2] * l[2]);
    }
    /* per body that carries triangles: each sphere against each of its triangles, in the body's frame */
    for (Py_ssize_t body = 0; body < bodies; body++) {
        Py_ssize_t first = triangle_start[body], last = triangle_start[body + 1], width = last - first;
        double *rows = table + spheres * first;
        for (Py_ssize_t s = 0; s < spheres; s++) {
            double point[3];
            const double *c = centres + 3 * s;
            if (body_rows[body] < 0) {
                memcpy(point, c, sizeof point);
            } else {
                const double *p = q + 6 * body_rows[body], *r = rotations + 9 * body_rows[body];
                double d[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
                for (int k = 0; k < 3; k++) point[k] = d[0] * r[k] + d[1] * r[3 + k] + d[2] * r[6 + k];
            }
            for (Py_ssize_t j = first; j < last; j++) {
                const double *n = normals + 3 * j, *e = outward + 9 * j, *o = edge_offsets + 3 * j;
                double plane = point[0] * n[0] + point[1] * n[1] + point[2] * n[2] - plane_offsets[j];
                double outside = 0.0;
                for (int edge = 0; edge < 3; edge++) {
                    const double *w = e + 3 * edge;
                    double reach = point[0] * w[0] + point[1] * w[1] + point[2] * w[2] - o[edge];
                    if (reach > outside) outside = reach;
                }
                rows[s * width + (j - first)] = sqrt(plane * plane + outside * outside);
            }
        }
    }
    for (Py_ssize_t p = 0; p < st; p++) out[p] = table[st_flat[p]] - st_radius[p];
    for (Py_ssize_t d = 0; d < distances; d++) {
        const double *a = centres + 3 * ss_a[d], *c = centres + 3 * ss_b[d];
        double x = a[0] - c[0], y = a[1] - c[1], z = a[2] - c[2];
        distance[d] = sqrt(x * x + y * y + z * z);
    }
    for (Py_ssize_t p = 0; p < ss; p++) out[st + p] = distance[ss_row[p]] - ss_touch[p];
    result = Py_None;
    Py_INCREF(result);
done:
    for (int i = 0; i < ARGUMENTS; i++)
        if (b[i].held) PyBuffer_Release(&b[i].view);
    return result;
}

static PyMethodDef METHODS[] = {
    {"gaps", gaps, METH_VARARGS,
     "gaps(q, sphere_rows, local, body_rows, triangle_start, normals, plane_offsets, outward, edge_offsets, "
     "st_flat, st_radius, ss_a, ss_b, ss_row, ss_touch, scratch, out): every pair's gap bound into out, m"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef MODULE = {PyModuleDef_HEAD_INIT, "_gapkernel",
                                    "The pair gaps' compiled path (see hbexu.contact.pairs).", -1, METHODS,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__gapkernel(void) { return PyModule_Create(&MODULE); }
