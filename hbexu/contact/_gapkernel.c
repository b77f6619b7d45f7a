/* Every contact pair's gap bound, the switching decision and the strike check in one call each: the compiled path
 * of hbexu.contact.pairs.PairContacts.gaps_m, .update and .striking_frequency_rad_s.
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
 * nor Python objects inside the loops; the pairs' tables, which do not change during a run, are checked and
 * copied once (tables()), so that a call between two chunks (gaps()) checks only the state and the output. The numpy path stays the reference the tests compare this with.
 *
 * The same extension holds the post-processing's rotation stacks (rotation_matrices, rotation_vectors, products,
 * rotate:
 * hbexu.rotation_stacks), which numpy works out in some twenty passes over each record.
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

enum { FLOAT64, INT64, BOOL };
static const char *KINDS[] = {"float64", "int64", "bool"};

/* a C-contiguous buffer of one kind of item; the error names the function and the argument */
static int get_buffer(PyObject *object, Buffer *buffer, int kind, int writable, const char *function,
                      const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(object, &buffer->view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s: %s must be a C-contiguous%s array", function, name,
                     writable ? " writable" : "");
        return -1;
    }
    buffer->held = 1;
    const char *format = buffer->view.format ? buffer->view.format : "B";
    int ok = kind == FLOAT64 ? strcmp(format, "d") == 0
           : kind == INT64  ? (strcmp(format, "l") == 0 || strcmp(format, "q") == 0) && buffer->view.itemsize == 8
                            : strcmp(format, "?") == 0;
    if (!ok) {
        PyErr_Format(PyExc_TypeError, "%s: %s must be a %s array, got format %s", function, name, KINDS[kind],
                     format);
        return -1;
    }
    return 0;
}

static void release(Buffer *buffers, int n) {
    for (int i = 0; i < n; i++)
        if (buffers[i].held) PyBuffer_Release(&buffers[i].view);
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

/* The pairs' tables, checked once and copied (a table a caller changes afterwards cannot reach past an array):
 * per sphere its node row and local centre, per body carrying triangles its node row (-1: fixed) and first
 * triangle, per triangle its plane and edge normals, per pair its place in the sphere-by-triangle table or its
 * sphere-pair distance, with its radius or touching distance; and the scratch the computation writes. */
typedef struct {
    PyObject_HEAD
    Py_ssize_t nodes, spheres, bodies, triangles, distances, st, ss;
    int64_t *sphere_rows, *body_rows, *triangle_start, *st_flat, *ss_a, *ss_b, *ss_row;
    double *local, *normals, *plane_offsets, *outward, *edge_offsets, *st_radius, *ss_touch, *scratch;
    void *memory;
} Tables;

static void tables_dealloc(Tables *self) {
    PyMem_Free(self->memory);
    PyObject_Free(self);
}

static PyTypeObject TablesType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "hbexu.contact._gapkernel.Tables",
    .tp_basicsize = sizeof(Tables),
    .tp_dealloc = (destructor)tables_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The pairs' tables for gaps(), made by tables().",
};

enum {
    SPHERE_ROWS, LOCAL, BODY_ROWS, TRIANGLE_START, NORMALS, PLANE_OFFSETS, OUTWARD, EDGE_OFFSETS, ST_FLAT,
    ST_RADIUS, SS_A, SS_B, SS_ROW, SS_TOUCH, ARGUMENTS
};
static const char *NAMES[ARGUMENTS] = {
    "sphere_rows", "local", "body_rows", "triangle_start", "normals", "plane_offsets", "outward",
    "edge_offsets", "st_flat", "st_radius", "ss_a", "ss_b", "ss_row", "ss_touch"};
static const int KIND[ARGUMENTS] = {INT64, FLOAT64, INT64, INT64, FLOAT64, FLOAT64, FLOAT64, FLOAT64,
                                    INT64, FLOAT64, INT64, INT64, INT64, FLOAT64};

static PyObject *tables(PyObject *self, PyObject *args) {
    (void)self;
    if (PyTuple_GET_SIZE(args) != ARGUMENTS + 1) {
        PyErr_Format(PyExc_TypeError, "gaps: tables takes the node count and %d arrays, got %zd arguments",
                     ARGUMENTS, PyTuple_GET_SIZE(args));
        return NULL;
    }
    Py_ssize_t nodes = PyLong_AsSsize_t(PyTuple_GET_ITEM(args, 0));
    if (nodes < 0) {
        if (!PyErr_Occurred()) PyErr_Format(PyExc_ValueError, "gaps: the node count must be >= 0, got %zd", nodes);
        return NULL;
    }
    Buffer b[ARGUMENTS];
    memset(b, 0, sizeof b);
    Tables *result = NULL;
    for (int i = 0; i < ARGUMENTS; i++)
        if (get_buffer(PyTuple_GET_ITEM(args, i + 1), &b[i], KIND[i], 0, "gaps", NAMES[i]) < 0) goto done;

    const int64_t *sphere_rows = b[SPHERE_ROWS].view.buf, *body_rows = b[BODY_ROWS].view.buf;
    const int64_t *triangle_start = b[TRIANGLE_START].view.buf, *st_flat = b[ST_FLAT].view.buf;
    const int64_t *ss_a = b[SS_A].view.buf, *ss_b = b[SS_B].view.buf, *ss_row = b[SS_ROW].view.buf;
    Py_ssize_t spheres = count(&b[SPHERE_ROWS]), bodies = count(&b[BODY_ROWS]);
    Py_ssize_t triangles = count(&b[PLANE_OFFSETS]), distances = count(&b[SS_A]);
    Py_ssize_t st = count(&b[ST_FLAT]), ss = count(&b[SS_ROW]);
    if (count(&b[LOCAL]) != 3 * spheres || count(&b[TRIANGLE_START]) != bodies + 1 ||
        count(&b[NORMALS]) != 3 * triangles || count(&b[OUTWARD]) != 9 * triangles ||
        count(&b[EDGE_OFFSETS]) != 3 * triangles || count(&b[ST_RADIUS]) != st || count(&b[SS_B]) != distances ||
        count(&b[SS_TOUCH]) != ss || triangle_start[0] != 0 || triangle_start[bodies] != triangles) {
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

    /* one block: the tables in argument order (all 8-byte items), then the scratch (rotations, centres, the
     * sphere-by-triangle table, the distances) */
    Py_ssize_t scratch = 9 * nodes + 3 * spheres + spheres * triangles + distances, total = scratch;
    for (int i = 0; i < ARGUMENTS; i++) total += count(&b[i]);
    result = PyObject_New(Tables, &TablesType);
    if (result == NULL) goto done;
    result->memory = NULL;
    result->memory = PyMem_Malloc((size_t)(total > 0 ? total : 1) * 8);
    if (result->memory == NULL) {
        Py_DECREF(result);
        result = NULL;
        PyErr_NoMemory();
        goto done;
    }
    char *at = result->memory;
    void *copies[ARGUMENTS];
    for (int i = 0; i < ARGUMENTS; i++) {
        copies[i] = at;
        memcpy(at, b[i].view.buf, (size_t)b[i].view.len);
        at += b[i].view.len;
    }
    result->nodes = nodes, result->spheres = spheres, result->bodies = bodies, result->triangles = triangles;
    result->distances = distances, result->st = st, result->ss = ss;
    result->sphere_rows = copies[SPHERE_ROWS], result->local = copies[LOCAL], result->body_rows = copies[BODY_ROWS];
    result->triangle_start = copies[TRIANGLE_START], result->normals = copies[NORMALS];
    result->plane_offsets = copies[PLANE_OFFSETS], result->outward = copies[OUTWARD];
    result->edge_offsets = copies[EDGE_OFFSETS], result->st_flat = copies[ST_FLAT];
    result->st_radius = copies[ST_RADIUS], result->ss_a = copies[SS_A], result->ss_b = copies[SS_B];
    result->ss_row = copies[SS_ROW], result->ss_touch = copies[SS_TOUCH], result->scratch = (double *)at;
done:
    release(b, ARGUMENTS);
    return (PyObject *)result;
}

static PyObject *gaps(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *tables_object, *q_object, *out_object;
    if (!PyArg_ParseTuple(args, "O!OO:gaps", &TablesType, &tables_object, &q_object, &out_object)) return NULL;
    const Tables *t = (const Tables *)tables_object;
    Buffer b[2];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    if (get_buffer(q_object, &b[0], FLOAT64, 0, "gaps", "q") < 0 ||
        get_buffer(out_object, &b[1], FLOAT64, 1, "gaps", "out") < 0)
        goto done;
    if (count(&b[0]) != 6 * t->nodes || count(&b[1]) != t->st + t->ss) {
        PyErr_SetString(PyExc_ValueError, "gaps: the arrays' sizes do not match (see PairContacts.gaps_m)");
        goto done;
    }
    const double *q = b[0].view.buf;
    double *out = b[1].view.buf;
    const Py_ssize_t nodes = t->nodes, spheres = t->spheres, triangles = t->triangles;
    double *rotations = t->scratch, *centres = rotations + 9 * nodes, *table = centres + 3 * spheres;
    double *distance = table + spheres * triangles;
    for (Py_ssize_t n = 0; n < nodes; n++) rotation_matrix(q + 6 * n + 3, rotations + 9 * n);
    for (Py_ssize_t s = 0; s < spheres; s++) {
        const double *p = q + 6 * t->sphere_rows[s], *r = rotations + 9 * t->sphere_rows[s], *l = t->local + 3 * s;
        for (int i = 0; i < 3; i++) centres[3 * s + i] = p[i] + (r[3 * i] * l[0] + r[3 * i + 1] * l[1] + r[3 * i + 2] * l[2]);
    }
    /* per body that carries triangles: each sphere against each of its triangles, in the body's frame */
    for (Py_ssize_t body = 0; body < t->bodies; body++) {
        Py_ssize_t first = t->triangle_start[body], last = t->triangle_start[body + 1], width = last - first;
        double *rows = table + spheres * first;
        for (Py_ssize_t s = 0; s < spheres; s++) {
            double point[3];
            const double *c = centres + 3 * s;
            if (t->body_rows[body] < 0) {
                memcpy(point, c, sizeof point);
            } else {
                const double *p = q + 6 * t->body_rows[body], *r = rotations + 9 * t->body_rows[body];
                double d[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
                for (int k = 0; k < 3; k++) point[k] = d[0] * r[k] + d[1] * r[3 + k] + d[2] * r[6 + k];
            }
            for (Py_ssize_t j = first; j < last; j++) {
                const double *n = t->normals + 3 * j, *e = t->outward + 9 * j, *o = t->edge_offsets + 3 * j;
                double plane = point[0] * n[0] + point[1] * n[1] + point[2] * n[2] - t->plane_offsets[j];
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
    for (Py_ssize_t p = 0; p < t->st; p++) out[p] = table[t->st_flat[p]] - t->st_radius[p];
    for (Py_ssize_t d = 0; d < t->distances; d++) {
        const double *a = centres + 3 * t->ss_a[d], *c = centres + 3 * t->ss_b[d];
        double x = a[0] - c[0], y = a[1] - c[1], z = a[2] - c[2];
        distance[d] = sqrt(x * x + y * y + z * z);
    }
    for (Py_ssize_t p = 0; p < t->ss; p++) out[t->st + p] = distance[t->ss_row[p]] - t->ss_touch[p];
    result = Py_None;
    Py_INCREF(result);
done:
    release(b, 2);
    return result;
}

/* The switching decision of PairContacts.update over every pair, in its order of operations (so the same to
 * the last bit): wanted = gap < margin, or gap < lead * closing speed (with closing speeds), or an initial
 * contact (with initial); returns (largest closing speed, at least 0; nearest gap of a pair not wanted, inf
 * if none; whether wanted differs from active). NaN propagates into the first two as numpy's max and min do. */
static PyObject *switching(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *gaps_object, *margins_object, *closing_object, *initial_object, *active_object, *wanted_object;
    double lead;
    if (!PyArg_ParseTuple(args, "OOOdOOO:switching", &gaps_object, &margins_object, &closing_object, &lead,
                          &initial_object, &active_object, &wanted_object))
        return NULL;
    enum { GAPS, MARGINS, CLOSING, INITIAL, ACTIVE, WANTED, N };
    Buffer b[N];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    PyObject *objects[N] = {gaps_object, margins_object, closing_object, initial_object, active_object, wanted_object};
    static const char *names[N] = {"gaps", "margins", "closing", "initial", "active", "wanted"};
    static const int kinds[N] = {FLOAT64, FLOAT64, FLOAT64, BOOL, BOOL, BOOL};
    for (int i = 0; i < N; i++) {
        if ((i == CLOSING || i == INITIAL) && objects[i] == Py_None) continue;
        if (get_buffer(objects[i], &b[i], kinds[i], i == WANTED, "switching", names[i]) < 0) goto done;
    }
    Py_ssize_t n = count(&b[GAPS]);
    for (int i = 1; i < N; i++)
        if (b[i].held && count(&b[i]) != n) {
            PyErr_Format(PyExc_ValueError, "switching: %s has %zd items, gaps %zd", names[i], count(&b[i]), n);
            goto done;
        }
    const double *gaps = b[GAPS].view.buf, *margins = b[MARGINS].view.buf;
    const double *closing = b[CLOSING].held ? b[CLOSING].view.buf : NULL;
    const char *initial = b[INITIAL].held ? b[INITIAL].view.buf : NULL, *active = b[ACTIVE].view.buf;
    char *wanted = b[WANTED].view.buf;
    double largest = 0.0, nearest = Py_HUGE_VAL;
    int differs = 0, nan_closing = 0, nan_gap = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        double gap = gaps[i];
        char want = gap < margins[i];
        if (closing) {
            double speed = closing[i];
            want |= gap < lead * speed;
            if (speed != speed) nan_closing = 1;
            else if (speed > largest) largest = speed;
        }
        if (initial) want |= initial[i] != 0;
        wanted[i] = want;
        if (!want) {
            if (gap != gap) nan_gap = 1;
            else if (gap < nearest) nearest = gap;
        }
        differs |= want != (active[i] != 0);
    }
    result = Py_BuildValue("ddO", nan_closing ? Py_NAN : largest, nan_gap ? Py_NAN : nearest,
                           differs ? Py_True : Py_False);
done:
    release(b, N);
    return result;
}

/* The highest design frequency of the switched-on pairs that closed faster than speed and touch within `within`
 * seconds at that speed (PairContacts.striking_frequency_rad_s; 0 when none). */
static PyObject *striking(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *objects[4];
    double speed, within;
    if (!PyArg_ParseTuple(args, "OOOOdd:striking", &objects[0], &objects[1], &objects[2], &objects[3], &speed,
                          &within))
        return NULL;
    enum { ACTIVE, CLOSING, GAPS, FREQUENCY, N };
    static const char *names[N] = {"active", "closing", "gaps", "frequency"};
    static const int kinds[N] = {BOOL, FLOAT64, FLOAT64, FLOAT64};
    Buffer b[N];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    for (int i = 0; i < N; i++)
        if (get_buffer(objects[i], &b[i], kinds[i], 0, "striking", names[i]) < 0) goto done;
    Py_ssize_t n = count(&b[ACTIVE]);
    for (int i = 1; i < N; i++)
        if (count(&b[i]) != n) {
            PyErr_Format(PyExc_ValueError, "striking: %s has %zd items, active %zd", names[i], count(&b[i]), n);
            goto done;
        }
    const char *active = b[ACTIVE].view.buf;
    const double *closing = b[CLOSING].view.buf, *gaps = b[GAPS].view.buf, *frequency = b[FREQUENCY].view.buf;
    double highest = 0.0;
    for (Py_ssize_t i = 0; i < n; i++)
        if (active[i] && closing[i] > speed && gaps[i] < closing[i] * within && frequency[i] > highest)
            highest = frequency[i];
    result = PyFloat_FromDouble(highest);
done:
    release(b, N);
    return result;
}

/* Rotation stacks of a whole record (hbexu.rotation_stacks, the post-processing's 10^4-10^5 samples per segment),
 * with the formulas and the order of operations of hbexu.rotations; the two agree to rounding (libm's sines and
 * numpy's differ in the last bit). */

/* rotation vector (axis times angle, |angle| <= pi) of a row-major 3 x 3 rotation matrix: Shepperd's method as
 * in hbexu.rotations.matrix_to_rotation_vector (the largest quaternion component first, w >= 0) */
static void rotation_vector(const double *m, double *out) {
    double d0 = m[0], d1 = m[4], d2 = m[8];
    double trace = d0 + d1 + d2;
    double big[4] = {1.0 + trace, 1.0 + d0 - d1 - d2, 1.0 - d0 + d1 - d2, 1.0 - d0 - d1 + d2};
    double wx = m[7] - m[5], wy = m[2] - m[6], wz = m[3] - m[1];
    double xy = m[1] + m[3], xz = m[2] + m[6], yz = m[5] + m[7];
    const double products[4][4] = {{big[0], wx, wy, wz}, {wx, big[1], xy, xz}, {wy, xy, big[2], yz},
                                   {wz, xz, yz, big[3]}};
    int k = 0; /* numpy's argmax of (trace, d0, d1, d2): the first of equal largest */
    double largest = trace;
    if (d0 > largest) { k = 1; largest = d0; }
    if (d1 > largest) { k = 2; largest = d1; }
    if (d2 > largest) k = 3;
    double s = 2.0 * sqrt(big[k]), q[4];
    for (int j = 0; j < 4; j++) q[j] = j == k ? 0.25 * s : products[k][j] / s;
    if (q[0] < 0)
        for (int j = 0; j < 4; j++) q[j] = -q[j];
    double norm = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double factor = norm < 1e-8 ? 2.0 / q[0] : 2.0 * atan2(norm, q[0]) / norm;
    for (int j = 0; j < 3; j++) out[j] = factor * q[j + 1];
}

/* the stack's item count (items of `per` numbers each) or -1 with the error set */
static Py_ssize_t stack_count(const Buffer *buffer, Py_ssize_t per, const char *function, const char *name) {
    if (count(buffer) % per) {
        PyErr_Format(PyExc_ValueError, "%s: %s has %zd numbers, not a multiple of %zd", function, name,
                     count(buffer), per);
        return -1;
    }
    return count(buffer) / per;
}

/* one stack in (`in_per` numbers an item), one out (`out_per`), the same item count: `item` applied to each */
static PyObject *map_stack(PyObject *args, const char *format, const char *function, Py_ssize_t in_per,
                           Py_ssize_t out_per, void (*item)(const double *, double *)) {
    PyObject *in_object, *out_object, *result = NULL;
    Buffer b[2];
    memset(b, 0, sizeof b);
    if (!PyArg_ParseTuple(args, format, &in_object, &out_object)) return NULL;
    if (get_buffer(in_object, &b[0], FLOAT64, 0, function, "the input") < 0 ||
        get_buffer(out_object, &b[1], FLOAT64, 1, function, "out") < 0)
        goto done;
    Py_ssize_t n = stack_count(&b[0], in_per, function, "the input");
    if (n < 0) goto done;
    if (stack_count(&b[1], out_per, function, "out") != n) {
        if (!PyErr_Occurred())
            PyErr_Format(PyExc_ValueError, "%s: out has room for %zd items, the input has %zd", function,
                         count(&b[1]) / out_per, n);
        goto done;
    }
    const double *in = b[0].view.buf;
    double *out = b[1].view.buf;
    for (Py_ssize_t i = 0; i < n; i++) item(in + in_per * i, out + out_per * i);
    result = Py_NewRef(Py_None);
done:
    release(b, 2);
    return result;
}

static PyObject *rotation_matrices(PyObject *self, PyObject *args) {
    (void)self;
    return map_stack(args, "OO:rotation_matrices", "rotation_matrices", 3, 9, rotation_matrix);
}

static PyObject *rotation_vectors(PyObject *self, PyObject *args) {
    (void)self;
    return map_stack(args, "OO:rotation_vectors", "rotation_vectors", 9, 3, rotation_vector);
}

/* (matrices, second, flag, out): the three buffers (out writable) and the item count of the first, a stack of
 * 3 x 3 matrices */
static int matrices_and_out(PyObject *args, const char *format, const char *function, const char *const names[3],
                            Buffer *b, int *flag, Py_ssize_t *n) {
    PyObject *objects[3];
    if (!PyArg_ParseTuple(args, format, &objects[0], &objects[1], flag, &objects[2])) return -1;
    for (int i = 0; i < 3; i++)
        if (get_buffer(objects[i], &b[i], FLOAT64, i == 2, function, names[i]) < 0) return -1;
    *n = stack_count(&b[0], 9, function, names[0]);
    return *n < 0 ? -1 : 0;
}

/* out = A^T B (transpose_a) or A B for stacks of row-major 3 x 3 matrices, each sum in the order j = 0, 1, 2 */
static PyObject *products(PyObject *self, PyObject *args) {
    (void)self;
    static const char *const names[3] = {"a", "b", "out"};
    Buffer b[3];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    int transpose_a;
    Py_ssize_t n;
    if (matrices_and_out(args, "OOpO:products", "products", names, b, &transpose_a, &n) < 0) goto done;
    for (int i = 1; i < 3; i++)
        if (count(&b[i]) != 9 * n) {
            PyErr_Format(PyExc_ValueError, "products: %s has %zd numbers, a %zd", names[i], count(&b[i]), 9 * n);
            goto done;
        }
    const double *a = b[0].view.buf, *c = b[1].view.buf;
    double *out = b[2].view.buf;
    if (out == a || out == c) {
        PyErr_SetString(PyExc_ValueError, "products: out must not be one of the factors");
        goto done;
    }
    for (Py_ssize_t item = 0; item < n; item++) {
        const double *x = a + 9 * item, *y = c + 9 * item;
        double *z = out + 9 * item;
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) {
                double sum = 0.0;
                for (int j = 0; j < 3; j++) sum += (transpose_a ? x[3 * j + i] : x[3 * i + j]) * y[3 * j + k];
                z[3 * i + k] = sum;
            }
    }
    result = Py_NewRef(Py_None);
done:
    release(b, 3);
    return result;
}

/* out = R^T v (transpose) or R v for a stack of row-major 3 x 3 matrices and one vector each (or one vector for
 * all: 3 numbers), each sum in the order j = 0, 1, 2 */
static PyObject *rotate(PyObject *self, PyObject *args) {
    (void)self;
    static const char *const names[3] = {"matrices", "vectors", "out"};
    Buffer b[3];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    int transpose;
    Py_ssize_t n;
    if (matrices_and_out(args, "OOpO:rotate", "rotate", names, b, &transpose, &n) < 0) goto done;
    for (int i = 1; i < 3; i++)
        if (count(&b[i]) != 3 * n && !(i == 1 && count(&b[i]) == 3)) {
            PyErr_Format(PyExc_ValueError, "rotate: %s has %zd numbers, the %zd matrices need %zd%s", names[i],
                         count(&b[i]), n, 3 * n, i == 1 ? " (or 3: one for all)" : "");
            goto done;
        }
    Py_ssize_t step = count(&b[1]) == 3 * n ? 3 : 0;
    const double *m = b[0].view.buf, *v = b[1].view.buf;
    double *out = b[2].view.buf;
    if (out == v) {
        PyErr_SetString(PyExc_ValueError, "rotate: out must not be the vectors");
        goto done;
    }
    for (Py_ssize_t item = 0; item < n; item++) {
        const double *r = m + 9 * item, *x = v + step * item;
        double *y = out + 3 * item;
        for (int i = 0; i < 3; i++) {
            double sum = 0.0;
            for (int j = 0; j < 3; j++) sum += (transpose ? r[3 * j + i] : r[3 * i + j]) * x[j];
            y[i] = sum;
        }
    }
    result = Py_NewRef(Py_None);
done:
    release(b, 3);
    return result;
}

/* The body's kinetic and potential energy (J), its fastest segment CG speed and its whole-body CG speed (m/s)
 * from rotation-vector nodes' total coordinates q and velocities q_t (n x 6: position, rotation vector; velocity,
 * angular velocity in the node frame): hbexu.scenarios.recorder.StepRecorder.energies_J between two chunks,
 * where numpy needs a dozen small calls (about 25 us). rows: the body's nodes, with mass and inertia each. */
static PyObject *energies(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *objects[5];
    double g;
    if (!PyArg_ParseTuple(args, "OOOOOd:energies", &objects[0], &objects[1], &objects[2], &objects[3], &objects[4],
                          &g))
        return NULL;
    enum { Q, Q_T, ROWS, MASS, INERTIA, N };
    static const char *names[N] = {"q", "q_t", "rows", "mass", "inertia"};
    static const int kinds[N] = {FLOAT64, FLOAT64, INT64, FLOAT64, FLOAT64};
    Buffer b[N];
    memset(b, 0, sizeof b);
    PyObject *result = NULL;
    for (int i = 0; i < N; i++)
        if (get_buffer(objects[i], &b[i], kinds[i], 0, "energies", names[i]) < 0) goto done;
    Py_ssize_t nodes = stack_count(&b[Q], 6, "energies", "q"), k = count(&b[ROWS]);
    if (nodes < 0) goto done;
    if (count(&b[Q_T]) != 6 * nodes || count(&b[MASS]) != k || count(&b[INERTIA]) != 9 * k || k == 0) {
        PyErr_Format(PyExc_ValueError, "energies: q_t has %zd numbers, q %zd; mass %zd and inertia %zd for %zd rows "
                     "(at least one)", count(&b[Q_T]), 6 * nodes, count(&b[MASS]), count(&b[INERTIA]) / 9, k);
        goto done;
    }
    const double *q = b[Q].view.buf, *q_t = b[Q_T].view.buf, *mass = b[MASS].view.buf,
                 *inertia = b[INERTIA].view.buf;
    const int64_t *rows = b[ROWS].view.buf;
    double translation = 0.0, spin = 0.0, height = 0.0, fastest = 0.0, total = 0.0, momentum[3] = {0.0, 0.0, 0.0};
    for (Py_ssize_t i = 0; i < k; i++) {
        if (rows[i] < 0 || rows[i] >= nodes) {
            PyErr_Format(PyExc_IndexError, "energies: row %lld of %zd nodes", (long long)rows[i], nodes);
            goto done;
        }
        const double *v = q_t + 6 * rows[i], *w = v + 3, *inertia_i = inertia + 9 * i;
        double speed2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        translation += mass[i] * speed2;
        for (int r = 0; r < 3; r++)
            spin += w[r] * (inertia_i[3 * r] * w[0] + inertia_i[3 * r + 1] * w[1] + inertia_i[3 * r + 2] * w[2]);
        height += mass[i] * q[6 * rows[i] + 2];
        if (speed2 > fastest) fastest = speed2;
        for (int r = 0; r < 3; r++) momentum[r] += mass[i] * v[r];
        total += mass[i];
    }
    double body = sqrt(momentum[0] * momentum[0] + momentum[1] * momentum[1] + momentum[2] * momentum[2]) / total;
    result = Py_BuildValue("dddd", 0.5 * (translation + spin), g * height, sqrt(fastest), body);
done:
    release(b, N);
    return result;
}

static PyMethodDef METHODS[] = {
    {"tables", tables, METH_VARARGS,
     "tables(nodes, sphere_rows, local, body_rows, triangle_start, normals, plane_offsets, outward, edge_offsets, "
     "st_flat, st_radius, ss_a, ss_b, ss_row, ss_touch) -> the pairs' tables for gaps(), checked and copied"},
    {"gaps", gaps, METH_VARARGS, "gaps(tables, q, out): every pair's gap bound into out, m"},
    {"switching", switching, METH_VARARGS,
     "switching(gaps, margins, closing or None, lead_s, initial or None, active, wanted) -> (largest closing "
     "speed, nearest gap not wanted, wanted differs from active); wanted is written"},
    {"striking", striking, METH_VARARGS,
     "striking(active, closing, gaps, frequency, speed, within) -> the highest frequency of the striking pairs"},
    {"rotation_matrices", rotation_matrices, METH_VARARGS,
     "rotation_matrices(vectors, out): the rotation matrix of each rotation vector into out (n x 9 numbers)"},
    {"rotation_vectors", rotation_vectors, METH_VARARGS,
     "rotation_vectors(matrices, out): the rotation vector of each rotation matrix into out (n x 3 numbers)"},
    {"products", products, METH_VARARGS,
     "products(a, b, transpose_a, out): A^T B (transpose_a) or A B of each pair of 3 x 3 matrices into out"},
    {"energies", energies, METH_VARARGS,
     "energies(q, q_t, rows, mass, inertia, g) -> (kinetic J, potential J, fastest CG speed, body CG speed m/s)"},
    {"rotate", rotate, METH_VARARGS,
     "rotate(matrices, vectors, transpose, out): R^T v (transpose) or R v of each matrix and its vector into out"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef MODULE = {PyModuleDef_HEAD_INIT, "_gapkernel",
                                    "The pair gaps' compiled path (see hbexu.contact.pairs) and the rotation "
                                    "stacks' (see hbexu.rotation_stacks).", -1, METHODS,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__gapkernel(void) {
    if (PyType_Ready(&TablesType) < 0) return NULL;
    return PyModule_Create(&MODULE);
}
