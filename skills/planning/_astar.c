/*
 * Compiled grid searches for skills.planning.search (seed-spatial §4.1, §18.5).
 *
 * The graph is the 8-connected grid of a Grid's free cells, given as one byte per cell whose bit k
 * says whether an edge leaves the cell in direction k (the order of search._OFFSETS), and, when
 * per-edge weights are given, ``edge_of[cell * 8 + k]`` = that edge's index in CSR order. The
 * weight of the edge u -> v in direction k is
 *
 *     w = step[k] * cost[v]  +  edge_w[edge_of[u * 8 + k]]
 *
 * with either term left out when its buffer is None; edges into ``closed`` cells and edges of weight
 * >= UNREACHABLE are never taken (the Python side gives them the weight BLOCKED). Exactly the cost
 * model of SearchGraph.edge_weights, read per cell, so no per-edge array is built per plan.
 *
 *   dijkstra(width, nbr, edge_of, step, closed, cost, edge_w, sources, dist, pred[, theta, acc[, i0, j0, bh, bw]])
 *       -> settled count
 *       Multi-source Dijkstra; fills dist (inf unreached) and pred (-9999 at sources / unreached).
 *       With theta (one angle per cell) it also fills acc with around's signed accumulated angle,
 *       the sum of wrap(theta[child] - theta[parent]) along the search tree (NaN unreached).
 *       With a box (rows i0..i0+bh-1, columns j0..j0+bw-1) holding every cell the search can
 *       reach, dist, pred, theta and acc are over the box only (pred: box-local indices), so a
 *       search in a small region touches small arrays; an open cell bordering the box raises.
 *   nearest(width, nbr, edge_of, step, closed, cost, edge_w, goals, start, landmarks, active, node_of, scale)
 *       -> None | (cost, [(row, col) of the cells from start to the nearest goal])
 *       A* run backwards from every goal cell to the start, with h(v) = scale * max(octile(v, start),
 *       max_{k in active} |L[v, k] - L[start, k]|) (ALT over the landmarks chosen for this query;
 *       L is (nodes, K), node-major so that one cell's distances share a cache line or two, nodes
 *       indexed by node_of); landmarks may be None (octile).
 *   component(width, mask, start, out) -> cell count
 *       The 8-connected component of ``start`` within ``mask`` (written as 0/1 into out).
 *
 * Buffers come through the buffer protocol (C-contiguous numpy arrays); the GIL is released
 * while searching, so plans in several threads run in parallel. Pure C99.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define UNREACHABLE 5e8
#define ABI 3 /* search.EXTENSION_ABI: bump both when a function's arguments or buffer layouts change */
#define NO_PRED (-9999)

/* ---------------------------------------------------------------- buffers */

typedef struct {
    Py_buffer view;
    int held;
} Buf;

static void buf_release(Buf *b) {
    if (b->held) {
        PyBuffer_Release(&b->view);
        b->held = 0;
    }
}

/* kind: 'd' float64, 'i' int32, 'q' int64, 'B' one-byte (bool / uint8). */
static int buf_get(PyObject *obj, Buf *b, char kind, const char *name, int writable, int optional) {
    b->held = 0;
    if (obj == Py_None) {
        if (optional) return 0;
        PyErr_Format(PyExc_TypeError, "%s must be an array, not None", name);
        return -1;
    }
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, &b->view, flags) < 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous%s array", name, writable ? " writable" : "");
        return -1;
    }
    b->held = 1;
    const char *f = b->view.format ? b->view.format : "B";
    if (*f == '<' || *f == '=' || *f == '@' || *f == '!' || *f == '>') f++;
    Py_ssize_t size = b->view.itemsize;
    int ok;
    switch (kind) {
    case 'd': ok = size == 8 && *f == 'd'; break;
    case 'i': ok = size == 4 && (*f == 'i' || *f == 'l'); break;
    case 'q': ok = size == 8 && (*f == 'q' || *f == 'l'); break;
    default: ok = size == 1 && (*f == 'B' || *f == '?' || *f == 'b' || *f == 'c'); break;
    }
    if (!ok) {
        const char *want = kind == 'd' ? "float64" : kind == 'i' ? "int32" : kind == 'q' ? "int64" : "bool/uint8";
        PyErr_Format(PyExc_TypeError, "%s must hold %s values (got format '%s', itemsize %zd)", name, want,
                     b->view.format ? b->view.format : "B", size);
        buf_release(b);
        return -1;
    }
    return 0;
}

static Py_ssize_t buf_len(const Buf *b) { return b->held ? b->view.len / b->view.itemsize : 0; }

/* ---------------------------------------------------------------- heap of (f, g, cell) */

typedef struct {
    double f;
    float tie; /* g, to break ties in f towards the deeper entry (an approximation is enough) */
    int32_t cell;
} Entry; /* 16 bytes; the exact g of a cell is read from the search's own array */

typedef struct {
    Entry *a;
    size_t n, cap;
} Heap;

/* Lower f first; on equal f the deeper entry (larger g), as A* usually breaks ties. With f_only
   (Dijkstra, where f = g and so tie = (float)f never decides: the second clause needs equal f and
   unequal tie) the comparison is on f alone: the same order, one comparison less per sift step.
   The heap functions take f_only as a constant, so each caller gets its own specialised code. */
static inline int entry_less(const Entry *x, const Entry *y, int f_only) {
    return x->f < y->f || (!f_only && x->f == y->f && x->tie > y->tie);
}

static inline int heap_push_by(Heap *h, double f, double g, int64_t cell, int f_only) {
    if (h->n == h->cap) {
        size_t cap = h->cap ? h->cap * 2 : 1024;
        Entry *a = (Entry *)realloc(h->a, cap * sizeof(Entry));
        if (!a) return -1;
        h->a = a;
        h->cap = cap;
    }
    size_t i = h->n++;
    Entry e = {f, (float)g, (int32_t)cell};
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!entry_less(&e, &h->a[p], f_only)) break;
        h->a[i] = h->a[p];
        i = p;
    }
    h->a[i] = e;
    return 0;
}

static inline Entry heap_pop_by(Heap *h, int f_only) {
    Entry top = h->a[0];
    Entry last = h->a[--h->n];
    size_t i = 0, n = h->n;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && entry_less(&h->a[c + 1], &h->a[c], f_only)) c++;
        if (!entry_less(&h->a[c], &last, f_only)) break;
        h->a[i] = h->a[c];
        i = c;
    }
    if (n) h->a[i] = last;
    return top;
}

static int heap_push(Heap *h, double f, double g, int64_t cell) { return heap_push_by(h, f, g, cell, 0); }
static Entry heap_pop(Heap *h) { return heap_pop_by(h, 0); }
static int heap_push_f(Heap *h, double f, int64_t cell) { return heap_push_by(h, f, f, cell, 1); }
static Entry heap_pop_f(Heap *h) { return heap_pop_by(h, 1); }

/* ---------------------------------------------------------------- the graph of one call */

typedef struct {
    Py_ssize_t ncells, width;
    const uint8_t *nbr;     /* bit k: an edge leaves the cell in direction k */
    const int32_t *edge_of; /* may be NULL when edge_w is */
    const double *step;
    const uint8_t *closed; /* may be NULL */
    const double *cost;    /* may be NULL */
    const double *edge_w;  /* may be NULL */
    Py_ssize_t nedges;
    int64_t off[8];
    int bad_edge; /* an edge index outside edge_w was met */
} Graph;

static const int DY[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
static const int DX[8] = {-1, 0, 1, -1, 1, -1, 0, 1};

/* Weight of the edge leaving u in direction k (into v = u + off[k]); < 0 when it cannot be taken. */
static inline double edge_weight(Graph *G, int64_t u, int k, int64_t v) {
    /* (the range test keeps memory safe whatever the bits say; SearchGraph never sets outward bits) */
    if (u < 0 || u >= G->ncells || v < 0 || v >= G->ncells || !((G->nbr[u] >> k) & 1)) return -1.0;
    if (G->closed && G->closed[v]) return -1.0;
    double w = 0.0;
    if (G->cost) w = G->step[k] * G->cost[v];
    if (G->edge_w) {
        int32_t e = G->edge_of[u * 8 + k];
        if (e < 0 || e >= G->nedges) {
            G->bad_edge = 1;
            return -1.0;
        }
        w = G->cost ? w + G->edge_w[e] : G->edge_w[e];
    }
    if (!(w < UNREACHABLE)) return -1.0; /* also NaN */
    return w;
}

#define NBUF 6 /* nbr, edge_of, step, closed, cost, edge_w */

/* Parse the arguments every search shares. On failure all buffers are released. */
static int graph_from(Graph *G, Py_ssize_t width, PyObject *nbr, PyObject *edge_of, PyObject *step,
                      PyObject *closed, PyObject *cost, PyObject *edge_w, Buf bufs[NBUF]) {
    memset(G, 0, sizeof(*G));
    for (int i = 0; i < NBUF; i++) bufs[i].held = 0;
    if (buf_get(nbr, &bufs[0], 'B', "nbr", 0, 0) < 0) goto fail;
    if (buf_get(edge_of, &bufs[1], 'i', "edge_of", 0, 1) < 0) goto fail;
    if (buf_get(step, &bufs[2], 'd', "step", 0, 0) < 0) goto fail;
    if (buf_get(closed, &bufs[3], 'B', "closed", 0, 1) < 0) goto fail;
    if (buf_get(cost, &bufs[4], 'd', "cost", 0, 1) < 0) goto fail;
    if (buf_get(edge_w, &bufs[5], 'd', "edge_w", 0, 1) < 0) goto fail;
    G->ncells = buf_len(&bufs[0]);
    G->width = width;
    if (width <= 0 || G->ncells % width != 0 || G->ncells >= INT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "nbr must hold one byte per cell of a grid of the given width");
        goto fail;
    }
    if (buf_len(&bufs[2]) != 8) {
        PyErr_SetString(PyExc_ValueError, "step must hold the 8 move lengths");
        goto fail;
    }
    if ((bufs[3].held && buf_len(&bufs[3]) != G->ncells) || (bufs[4].held && buf_len(&bufs[4]) != G->ncells)) {
        PyErr_SetString(PyExc_ValueError, "closed and cost must hold one value per grid cell");
        goto fail;
    }
    if (!bufs[4].held && !bufs[5].held) {
        PyErr_SetString(PyExc_ValueError, "give cell costs, edge weights or both");
        goto fail;
    }
    if (bufs[5].held && (!bufs[1].held || buf_len(&bufs[1]) != 8 * G->ncells)) {
        PyErr_SetString(PyExc_ValueError, "edge weights need edge_of with 8 entries per cell");
        goto fail;
    }
    G->nbr = (const uint8_t *)bufs[0].view.buf;
    G->edge_of = bufs[1].held ? (const int32_t *)bufs[1].view.buf : NULL;
    G->step = (const double *)bufs[2].view.buf;
    G->closed = bufs[3].held ? (const uint8_t *)bufs[3].view.buf : NULL;
    G->cost = bufs[4].held ? (const double *)bufs[4].view.buf : NULL;
    G->edge_w = bufs[5].held ? (const double *)bufs[5].view.buf : NULL;
    G->nedges = buf_len(&bufs[5]);
    for (int k = 0; k < 8; k++) G->off[k] = (int64_t)DY[k] * width + DX[k];
    return 0;
fail:
    for (int i = 0; i < NBUF; i++) buf_release(&bufs[i]);
    return -1;
}

static void release_all(Buf *bufs, int n) {
    for (int i = 0; i < n; i++) buf_release(&bufs[i]);
}

/* ---------------------------------------------------------------- dijkstra */

/* around's wrap of a difference of two angles in [-pi, pi] (path_around._wrap_difference) */
static inline double wrap_difference(double a) {
    const double pi = 3.141592653589793, two_pi = 2.0 * 3.141592653589793;
    double x = pi - a;
    return pi - (x < 0.0 ? x + two_pi : (x >= two_pi ? x - two_pi : x));
}

static PyObject *py_dijkstra(PyObject *self, PyObject *args) {
    Py_ssize_t width, i0 = 0, j0 = 0, bh = -1, bw = -1;
    PyObject *nbr, *edge_of, *step, *closed, *cost, *edge_w, *sources, *dist_o, *pred_o;
    PyObject *theta_o = Py_None, *acc_o = Py_None;
    if (!PyArg_ParseTuple(args, "nOOOOOOOOO|OOnnnn:dijkstra", &width, &nbr, &edge_of, &step, &closed, &cost,
                          &edge_w, &sources, &dist_o, &pred_o, &theta_o, &acc_o, &i0, &j0, &bh, &bw))
        return NULL;
    Graph G;
    Buf bufs[NBUF + 5];
    if (graph_from(&G, width, nbr, edge_of, step, closed, cost, edge_w, bufs) < 0) return NULL;
    Buf *extra = bufs + NBUF;
    for (int i = 0; i < 5; i++) extra[i].held = 0;
    if (buf_get(sources, &extra[0], 'q', "sources", 0, 0) < 0 || buf_get(dist_o, &extra[1], 'd', "dist", 1, 0) < 0 ||
        buf_get(pred_o, &extra[2], 'q', "pred", 1, 0) < 0 || buf_get(theta_o, &extra[3], 'd', "theta", 0, 1) < 0 ||
        buf_get(acc_o, &extra[4], 'd', "acc", 1, 1) < 0) {
        release_all(bufs, NBUF + 5);
        return NULL;
    }
    const Py_ssize_t height = G.ncells / width;
    if (bh < 0 && bw < 0) { /* no box: the whole grid */
        i0 = j0 = 0;
        bh = height;
        bw = width;
    }
    const char *err = NULL;
    if (i0 < 0 || j0 < 0 || bh < 1 || bw < 1 || i0 + bh > height || j0 + bw > width)
        err = "the box must lie inside the grid";
    const Py_ssize_t m = bh * bw; /* the search's own arrays are over the box */
    if (!err && (buf_len(&extra[1]) != m || buf_len(&extra[2]) != m || extra[3].held != extra[4].held ||
                 (extra[3].held && (buf_len(&extra[3]) != m || buf_len(&extra[4]) != m))))
        err = "dist, pred (and theta with acc, given together) must hold one value per cell of the box";
    const int64_t *src = (const int64_t *)extra[0].view.buf;
    Py_ssize_t nsrc = buf_len(&extra[0]);
    for (Py_ssize_t i = 0; i < nsrc && !err; i++) {
        if (src[i] < 0 || src[i] >= G.ncells || src[i] / width < i0 || src[i] / width >= i0 + bh ||
            src[i] % width < j0 || src[i] % width >= j0 + bw)
            err = "a source cell is outside the grid or the box";
    }
    if (err) {
        release_all(bufs, NBUF + 5);
        PyErr_SetString(PyExc_ValueError, err);
        return NULL;
    }
    double *dist = (double *)extra[1].view.buf;
    int64_t *pred = (int64_t *)extra[2].view.buf;
    const double *theta = extra[3].held ? (const double *)extra[3].view.buf : NULL;
    double *acc = extra[4].held ? (double *)extra[4].view.buf : NULL;
    int64_t loff[8];
    for (int k = 0; k < 8; k++) loff[k] = (int64_t)DY[k] * bw + DX[k];
    Py_ssize_t settled = 0;
    int nomem = 0, escaped = 0;
    uint8_t *done = NULL;
    Heap h = {NULL, 0, 0};
    Py_BEGIN_ALLOW_THREADS
    /* Cells are box-local below (l = (i - i0) * bw + (j - j0)); the graph's arrays are read at the
       grid index. With the whole grid as the box the two are the same. */
    done = (uint8_t *)calloc((size_t)m, 1);
    if (!done) nomem = 1;
    for (Py_ssize_t i = 0; i < m; i++) {
        dist[i] = INFINITY;
        pred[i] = NO_PRED;
    }
    if (acc)
        for (Py_ssize_t i = 0; i < m; i++) acc[i] = NAN;
    for (Py_ssize_t i = 0; i < nsrc && !nomem; i++) {
        int64_t l = (src[i] / width - i0) * bw + (src[i] % width - j0);
        if (dist[l] != 0.0) {
            dist[l] = 0.0;
            if (heap_push_f(&h, 0.0, l) < 0) nomem = 1;
        }
    }
    while (h.n && !nomem) {
        Entry e = heap_pop_f(&h);
        int64_t lu = e.cell;
        if (done[lu] || e.f > dist[lu]) continue; /* stale: a cheaper entry settled u (f = g here) */
        done[lu] = 1;
        settled++;
        /* Around's signed angle: pred[u] is final once u is settled, and was settled before u. */
        if (acc) acc[lu] = pred[lu] < 0 ? 0.0 : acc[pred[lu]] + wrap_difference(theta[lu] - theta[pred[lu]]);
        const double du = dist[lu];
        const int64_t li = lu / bw, lj = lu - li * bw;
        const int64_t u = (i0 + li) * width + (j0 + lj);
        const unsigned bits = G.nbr[u]; /* (u is in the grid: only in-grid cells are pushed) */
        for (int k = 0; k < 8; k++) {
            if (!((bits >> k) & 1)) continue;
            const int64_t v = u + G.off[k];
            if (v < 0 || v >= G.ncells) continue;
            const int64_t vi = li + DY[k], vj = lj + DX[k];
            if (vi < 0 || vi >= bh || vj < 0 || vj >= bw) { /* beyond the box: must be closed */
                if (!(G.closed && G.closed[v])) escaped = 1;
                continue;
            }
            const int64_t lv = lu + loff[k];
            /* The weight of edge_weight(), with the tests in an order that skips settled cells first. */
            if (done[lv] || (G.closed && G.closed[v])) continue;
            double w = G.cost ? G.step[k] * G.cost[v] : 0.0;
            if (G.edge_w) {
                int32_t ei = G.edge_of[u * 8 + k];
                if (ei < 0 || ei >= G.nedges) {
                    G.bad_edge = 1;
                    continue;
                }
                w = G.cost ? w + G.edge_w[ei] : G.edge_w[ei];
            }
            if (!(w < UNREACHABLE)) continue; /* also NaN */
            double ng = du + w;
            if (ng < dist[lv] && ng <= UNREACHABLE) {
                dist[lv] = ng;
                pred[lv] = lu;
                if (heap_push_f(&h, ng, lv) < 0) {
                    nomem = 1;
                    break;
                }
            }
        }
    }
    free(h.a);
    free(done);
    Py_END_ALLOW_THREADS
    int bad = G.bad_edge;
    release_all(bufs, NBUF + 5);
    if (nomem) return PyErr_NoMemory();
    if (bad) {
        PyErr_SetString(PyExc_ValueError, "edge_of names an edge beyond edge_w");
        return NULL;
    }
    if (escaped) {
        PyErr_SetString(PyExc_ValueError, "the search can leave the box: an open cell borders it");
        return NULL;
    }
    return PyLong_FromSsize_t(settled);
}

/* ---------------------------------------------------------------- nearest (backward A*) */

enum { UNSEEN = 0, OPEN = 1, CLOSED = 2, GOAL = 3, OPEN_GOAL = 4 }; /* OPEN_GOAL: open, a goal */

/* Per-search arrays over the grid. One spare set is kept between calls so that repeated searches
   reuse warm memory; it is taken and given back only while holding the GIL, and a search running
   concurrently in another thread simply allocates its own. g, hc and pred are valid only where
   state != UNSEEN, so only state is cleared per search. */
typedef struct {
    Py_ssize_t n;
    double *g, *hc;
    int32_t *pred;
    uint8_t *state;
} Scratch;

static Scratch *spare = NULL;

static void scratch_free(Scratch *s) {
    if (!s) return;
    free(s->g);
    free(s->hc);
    free(s->pred);
    free(s->state);
    free(s);
}

static Scratch *scratch_take(Py_ssize_t n) { /* GIL held */
    Scratch *s = spare;
    if (s && s->n == n) {
        spare = NULL;
        return s;
    }
    s = (Scratch *)calloc(1, sizeof(Scratch));
    if (!s) return NULL;
    s->n = n;
    s->g = (double *)malloc((size_t)n * sizeof(double));
    s->hc = (double *)malloc((size_t)n * sizeof(double));
    s->pred = (int32_t *)malloc((size_t)n * sizeof(int32_t));
    s->state = (uint8_t *)malloc((size_t)n);
    if (!s->g || !s->hc || !s->pred || !s->state) {
        scratch_free(s);
        return NULL;
    }
    return s;
}

static void scratch_give(Scratch *s) { /* GIL held */
    if (!s) return;
    if (spare == NULL) {
        spare = s;
    } else if (spare->n != s->n) {
        scratch_free(spare); /* keep the grid searched last */
        spare = s;
    } else {
        scratch_free(s);
    }
}

static PyObject *py_nearest(PyObject *self, PyObject *args) {
    Py_ssize_t width;
    long long start;
    double scale;
    PyObject *nbr, *edge_of, *step, *closed, *cost, *edge_w, *goals, *lm_o, *act_o, *node_o;
    if (!PyArg_ParseTuple(args, "nOOOOOOOLOOOd:nearest", &width, &nbr, &edge_of, &step, &closed, &cost, &edge_w,
                          &goals, &start, &lm_o, &act_o, &node_o, &scale))
        return NULL;
    Graph G;
    Buf bufs[NBUF + 4];
    if (graph_from(&G, width, nbr, edge_of, step, closed, cost, edge_w, bufs) < 0) return NULL;
    Buf *extra = bufs + NBUF;
    for (int i = 0; i < 4; i++) extra[i].held = 0;
    if (buf_get(goals, &extra[0], 'q', "goals", 0, 0) < 0 || buf_get(lm_o, &extra[1], 'd', "landmarks", 0, 1) < 0 ||
        buf_get(node_o, &extra[2], 'q', "node_of", 0, 1) < 0 || buf_get(act_o, &extra[3], 'q', "active", 0, 1) < 0) {
        release_all(bufs, NBUF + 4);
        return NULL;
    }
    const int64_t *goal = (const int64_t *)extra[0].view.buf;
    Py_ssize_t ngoal = buf_len(&extra[0]);
    const double *lm = extra[1].held ? (const double *)extra[1].view.buf : NULL;
    const int64_t *node_of = extra[2].held ? (const int64_t *)extra[2].view.buf : NULL;
    Py_ssize_t K = 0, nodes = 0, A = 0;
    const int64_t *act = extra[3].held ? (const int64_t *)extra[3].view.buf : NULL;
    double ls[64]; /* the start's distance to each active landmark */
    const char *err = NULL;
    if (start < 0 || start >= G.ncells) err = "the start cell is outside the grid";
    for (Py_ssize_t i = 0; i < ngoal && !err; i++)
        if (goal[i] < 0 || goal[i] >= G.ncells) err = "a goal cell is outside the grid";
    if (!err && lm) {
        if (!node_of || buf_len(&extra[2]) != G.ncells || extra[1].view.ndim != 2 || !act) {
            err = "landmarks must be (nodes, K) with active landmark indices and a node_of map over the grid";
        } else {
            nodes = extra[1].view.shape[0];
            K = extra[1].view.shape[1];
            A = buf_len(&extra[3]);
            if (A < 1 || A > 64) err = "between 1 and 64 active landmarks";
            for (Py_ssize_t a = 0; a < A && !err; a++)
                if (act[a] < 0 || act[a] >= K) err = "an active landmark index is out of range";
            if (!err && (node_of[start] < 0 || node_of[start] >= nodes)) err = "the start cell is not a landmark node";
            for (Py_ssize_t a = 0; a < A && !err; a++) ls[a] = lm[node_of[start] * K + act[a]];
        }
    }
    if (!err && !(scale > 0.0 && scale <= 1.0)) err = "scale must be in (0, 1]";
    if (err) {
        release_all(bufs, NBUF + 4);
        PyErr_SetString(PyExc_ValueError, err);
        return NULL;
    }
    const double straight = G.step[4], diagonal = G.step[0]; /* move lengths */
    const int64_t sy = start / width, sx = start % width;

    Scratch *scratch = scratch_take(G.ncells);
    if (!scratch) {
        release_all(bufs, NBUF + 4);
        return PyErr_NoMemory();
    }
    double *g = scratch->g, *hc = scratch->hc;
    int32_t *pred = scratch->pred;
    uint8_t *state = scratch->state;
    Heap hp = {NULL, 0, 0};
    int nomem = 0, found = 0, bad_node = 0;
    double found_cost = 0.0;
    Py_BEGIN_ALLOW_THREADS
    memset(state, UNSEEN, (size_t)G.ncells);
/* h(v): a lower bound on the cost of the cheapest path from v to the start (octile, ALT) */
#define HEUR(v, vy, vx, out)                                                              \
    do {                                                                                  \
        int64_t dy_ = (vy) - sy, dx_ = (vx) - sx;                                         \
        if (dy_ < 0) dy_ = -dy_;                                                          \
        if (dx_ < 0) dx_ = -dx_;                                                          \
        int64_t lo_ = dy_ < dx_ ? dy_ : dx_, hi_ = dy_ < dx_ ? dx_ : dy_;                \
        double b_ = straight * (double)(hi_ - lo_) + diagonal * (double)lo_;             \
        if (lm) {                                                                         \
            int64_t nv_ = node_of[v];                                                     \
            if (nv_ >= 0 && nv_ < nodes) {                                                \
                for (Py_ssize_t a_ = 0; a_ < A; a_++) {                                   \
                    double d_ = lm[nv_ * K + act[a_]] - ls[a_];                        \
                    if (d_ < 0) d_ = -d_;                                                 \
                    if (d_ > b_) b_ = d_;                                                 \
                }                                                                         \
            } else {                                                                      \
                bad_node = 1;                                                             \
            }                                                                             \
        }                                                                                 \
        (out) = b_ * scale;                                                               \
    } while (0)
    /* Seeds: the goal cells on the goal set's rim only. The nearest goal is entered from a cell
       outside the set (with positive weights a goal before it would be nearer), so a goal whose
       neighbours are all goals never ends a shortest path; it stays open at g = 0 without being
       queued, which also keeps the search out of the set's inside. */
    for (Py_ssize_t i = 0; i < ngoal; i++) state[goal[i]] = GOAL;
    for (Py_ssize_t i = 0; i < ngoal && !nomem; i++) {
        int64_t t = goal[i];
        if (state[t] != GOAL) continue; /* (listed twice) */
        state[t] = OPEN_GOAL;
        g[t] = 0.0;
        pred[t] = -1;
        const int64_t ty = t / width, tx = t - ty * width;
        int rim = 0;
        for (int k = 0; k < 8 && !rim; k++) {
            const int64_t ny = ty + DY[k], nx = tx + DX[k];
            if (ny < 0 || nx < 0 || nx >= width || (ny * width + nx) >= G.ncells) continue;
            const uint8_t st = state[ny * width + nx];
            rim = st != GOAL && st != OPEN_GOAL;
        }
        if (!rim) continue;
        HEUR(t, ty, tx, hc[t]);
        if (heap_push(&hp, hc[t], 0.0, t) < 0) nomem = 1;
    }
    while (hp.n && !nomem) {
        Entry e = heap_pop(&hp);
        int64_t v = e.cell;
        /* The first entry of v to come out has the least f = g + h(v), i.e. the best g: later ones
           are stale and find v closed. */
        if (state[v] == CLOSED) continue;
        state[v] = CLOSED;
        if (v == start) {
            found = 1;
            found_cost = g[v];
            break;
        }
        if (G.closed && G.closed[v]) continue; /* a closed cell has no usable edge into it */
        uint8_t bits = G.nbr[v];
        const int64_t vy = v / width, vx = v - vy * width;
        for (int j = 0; j < 8; j++) {
            if (!((bits >> j) & 1)) continue;
            int64_t u = v + G.off[j];
            if (u < 0 || u >= G.ncells || state[u] == CLOSED) continue; /* (settled: no weight needed) */
            double w = edge_weight(&G, u, 7 - j, v); /* the forward edge u -> v */
            if (w < 0.0) continue;
            double ng = g[v] + w;
            if (ng > UNREACHABLE) continue;
            if (state[u] == UNSEEN) {
                HEUR(u, vy + DY[j], vx + DX[j], hc[u]);
                state[u] = OPEN;
            } else if (!(ng < g[u])) {
                continue;
            }
            g[u] = ng;
            pred[u] = (int32_t)v;
            if (heap_push(&hp, ng + hc[u], ng, u) < 0) {
                nomem = 1;
                break;
            }
        }
    }
#undef HEUR
    free(hp.a);
    Py_END_ALLOW_THREADS
    int bad = G.bad_edge;
    release_all(bufs, NBUF + 4);
    PyObject *out = NULL;
    if (nomem) {
        PyErr_NoMemory();
    } else if (bad) {
        PyErr_SetString(PyExc_ValueError, "edge_of names an edge beyond edge_w");
    } else if (bad_node) {
        PyErr_SetString(PyExc_ValueError, "node_of maps a searched cell outside the landmark table");
    } else if (!found) {
        out = Py_None;
        Py_INCREF(out);
    } else {
        PyObject *cells = PyList_New(0);
        int64_t c = start;
        Py_ssize_t guard = 0;
        while (cells && c >= 0 && guard++ <= G.ncells) {
            PyObject *item = Py_BuildValue("(nn)", (Py_ssize_t)(c / width), (Py_ssize_t)(c % width));
            if (!item || PyList_Append(cells, item) < 0) {
                Py_XDECREF(item);
                Py_CLEAR(cells);
                break;
            }
            Py_DECREF(item);
            c = pred[c];
        }
        if (cells) out = Py_BuildValue("(dN)", found_cost, cells);
    }
    scratch_give(scratch);
    return out;
}

/* ---------------------------------------------------------------- component */

static PyObject *py_component(PyObject *self, PyObject *args) {
    Py_ssize_t width;
    long long start;
    PyObject *mask_o, *out_o;
    if (!PyArg_ParseTuple(args, "nOLO:component", &width, &mask_o, &start, &out_o)) return NULL;
    Buf b[2];
    b[0].held = b[1].held = 0;
    if (buf_get(mask_o, &b[0], 'B', "mask", 0, 0) < 0 || buf_get(out_o, &b[1], 'B', "out", 1, 0) < 0) {
        release_all(b, 2);
        return NULL;
    }
    Py_ssize_t n = buf_len(&b[0]);
    if (width <= 0 || n % width || buf_len(&b[1]) != n) {
        release_all(b, 2);
        PyErr_SetString(PyExc_ValueError, "mask and out must cover the same grid of the given width");
        return NULL;
    }
    if (start < 0 || start >= n) {
        release_all(b, 2);
        PyErr_SetString(PyExc_ValueError, "the start cell is outside the grid");
        return NULL;
    }
    const uint8_t *mask = (const uint8_t *)b[0].view.buf;
    uint8_t *out = (uint8_t *)b[1].view.buf;
    const Py_ssize_t height = n / width;
    Py_ssize_t count = 0;
    int nomem = 0;
    Py_BEGIN_ALLOW_THREADS
    /* Runs and union-find: cut every row into runs of mask cells, join each run with the runs of the
       row above that touch it (8-connectivity: overlapping once widened by one cell), then fill the
       runs whose root is the start's. About one pass over the bytes plus work per run, where a
       cell-by-cell fill revisits every cell from three rows. */
    memset(out, 0, (size_t)n);
    int32_t *x0 = NULL, *x1 = NULL, *parent = NULL, *first = NULL;
    if (mask[start]) {
        Py_ssize_t cap = 64 + n / 8;
        x0 = (int32_t *)malloc((size_t)cap * sizeof(int32_t));
        x1 = (int32_t *)malloc((size_t)cap * sizeof(int32_t));
        parent = (int32_t *)malloc((size_t)cap * sizeof(int32_t));
        first = (int32_t *)malloc((size_t)(height + 1) * sizeof(int32_t)); /* runs of row y: first[y]..first[y+1]-1 */
        if (!x0 || !x1 || !parent || !first) nomem = 1;
        Py_ssize_t nr = 0, start_run = -1;
        for (Py_ssize_t y = 0; y < height && !nomem; y++) {
            first[y] = (int32_t)nr;
            const uint8_t *row = mask + y * width;
            Py_ssize_t x = 0;
            while (x < width) {
                while (x < width && !row[x]) x++;
                if (x == width) break;
                Py_ssize_t a = x;
                while (x < width && row[x]) x++;
                if (nr == cap) {
                    cap *= 2;
                    int32_t *g0 = (int32_t *)realloc(x0, (size_t)cap * sizeof(int32_t));
                    if (g0) x0 = g0;
                    int32_t *g1 = (int32_t *)realloc(x1, (size_t)cap * sizeof(int32_t));
                    if (g1) x1 = g1;
                    int32_t *gp = (int32_t *)realloc(parent, (size_t)cap * sizeof(int32_t));
                    if (gp) parent = gp;
                    if (!g0 || !g1 || !gp) {
                        nomem = 1;
                        break;
                    }
                }
                x0[nr] = (int32_t)a;
                x1[nr] = (int32_t)(x - 1);
                parent[nr] = (int32_t)nr;
                if (y * width + a <= start && start < y * width + x) start_run = nr;
                nr++;
            }
        }
        if (!nomem) {
            first[height] = (int32_t)nr;
            for (Py_ssize_t y = 1; y < height; y++) {
                Py_ssize_t p = first[y - 1], pe = first[y];
                for (Py_ssize_t r = first[y]; r < first[y + 1]; r++) {
                    while (p < pe && x1[p] < x0[r] - 1) p++; /* runs above ending left of r's reach */
                    for (Py_ssize_t q = p; q < pe && x0[q] <= x1[r] + 1; q++) {
                        int32_t ra = (int32_t)r, rb = (int32_t)q; /* union by smaller index */
                        while (parent[ra] != ra) ra = parent[ra] = parent[parent[ra]];
                        while (parent[rb] != rb) rb = parent[rb] = parent[parent[rb]];
                        if (ra < rb) parent[rb] = ra;
                        else if (rb < ra) parent[ra] = rb;
                    }
                }
            }
            int32_t root = (int32_t)start_run;
            while (parent[root] != root) root = parent[root];
            for (Py_ssize_t y = 0; y < height; y++) {
                for (Py_ssize_t r = first[y]; r < first[y + 1]; r++) {
                    int32_t t = (int32_t)r;
                    while (parent[t] != t) t = parent[t] = parent[parent[t]];
                    if (t != root) continue;
                    memset(out + y * width + x0[r], 1, (size_t)(x1[r] - x0[r] + 1));
                    count += x1[r] - x0[r] + 1;
                }
            }
        }
    }
    free(x0);
    free(x1);
    free(parent);
    free(first);
    Py_END_ALLOW_THREADS
    release_all(b, 2);
    if (nomem) return PyErr_NoMemory();
    return PyLong_FromSsize_t(count);
}

/* ---------------------------------------------------------------- around's angle fields */

/* meet_points(width, acc, diff, side, out) -> marked count
 *
 * path_around.meet_points, compiled: mark (0/1 into out) every cell whose value is on ``side``
 * (side > 0: acc > 0; side < 0: acc < 0, i.e. meet_points(-acc)) and whose 8-neighbour's value
 * differs from it by >= diff (|a - b|, exactly the numpy test; NaN never meets). */
static PyObject *py_meet_points(PyObject *self, PyObject *args) {
    Py_ssize_t width;
    double diff;
    int side;
    PyObject *acc_o, *out_o;
    if (!PyArg_ParseTuple(args, "nOdiO:meet_points", &width, &acc_o, &diff, &side, &out_o)) return NULL;
    Buf b[2];
    b[0].held = b[1].held = 0;
    if (buf_get(acc_o, &b[0], 'd', "acc", 0, 0) < 0 || buf_get(out_o, &b[1], 'B', "out", 1, 0) < 0) {
        release_all(b, 2);
        return NULL;
    }
    Py_ssize_t n = buf_len(&b[0]);
    if (width <= 0 || n % width || buf_len(&b[1]) != n) {
        release_all(b, 2);
        PyErr_SetString(PyExc_ValueError, "acc and out must cover the same grid of the given width");
        return NULL;
    }
    const double *a = (const double *)b[0].view.buf;
    uint8_t *out = (uint8_t *)b[1].view.buf;
    const Py_ssize_t h = n / width, w = width;
    Py_ssize_t count = 0;
    Py_BEGIN_ALLOW_THREADS
    memset(out, 0, (size_t)n);
    static const int MY[4] = {0, 1, 1, 1}, MX[4] = {1, 0, 1, -1};
    for (Py_ssize_t i = 0; i < h; i++) {
        for (Py_ssize_t j = 0; j < w; j++) {
            const double x = a[i * w + j];
            if (isnan(x)) continue;
            for (int d = 0; d < 4; d++) {
                Py_ssize_t ni = i + MY[d], nj = j + MX[d];
                if (ni >= h || nj < 0 || nj >= w) continue;
                const double y = a[ni * w + nj];
                if (!(fabs(x - y) >= diff)) continue;
                if (side > 0 ? x > 0.0 : x < 0.0) out[i * w + j] = 1;
                if (side > 0 ? y > 0.0 : y < 0.0) out[ni * w + nj] = 1;
            }
        }
    }
    for (Py_ssize_t k = 0; k < n; k++) count += out[k];
    Py_END_ALLOW_THREADS
    release_all(b, 2);
    return PyLong_FromSsize_t(count);
}

/* path_to(width, pred, cell[, i0, j0]) -> [(row, col) from the search's source to cell]
 *
 * SearchResult.path_to's walk up the predecessor array (pred < 0 ends it), compiled; the cells
 * come out shifted by (i0, j0) (a box search's pred is over its box of the given width). */
static PyObject *py_path_to(PyObject *self, PyObject *args) {
    Py_ssize_t width, i0 = 0, j0 = 0;
    long long cell;
    PyObject *pred_o;
    if (!PyArg_ParseTuple(args, "nOL|nn:path_to", &width, &pred_o, &cell, &i0, &j0)) return NULL;
    Buf b;
    if (buf_get(pred_o, &b, 'q', "pred", 0, 0) < 0) return NULL;
    const Py_ssize_t n = buf_len(&b);
    const int64_t *pred = (const int64_t *)b.view.buf;
    if (width <= 0 || n % width || cell < 0 || cell >= n) {
        buf_release(&b);
        PyErr_SetString(PyExc_ValueError, "the cell must lie in a grid of the given width");
        return NULL;
    }
    Py_ssize_t len = 1;
    int64_t k = cell;
    while (pred[k] >= 0) {
        k = pred[k];
        if (k >= n || ++len > n) {
            buf_release(&b);
            PyErr_SetString(PyExc_ValueError, "pred is not a tree over the grid");
            return NULL;
        }
    }
    PyObject *out = PyList_New(len);
    if (!out) {
        buf_release(&b);
        return NULL;
    }
    k = cell;
    for (Py_ssize_t i = len - 1; i >= 0; i--) {
        PyObject *item = Py_BuildValue("(nn)", (Py_ssize_t)(k / width) + i0, (Py_ssize_t)(k % width) + j0);
        if (!item) {
            Py_DECREF(out);
            buf_release(&b);
            return NULL;
        }
        PyList_SET_ITEM(out, i, item);
        k = pred[k];
    }
    buf_release(&b);
    return out;
}

/* points_of(cells, res) -> (((x, y), ...), length)
 *
 * PlanContext._append_drive's conversion of a path's (row, col) cells to cell centres, compiled:
 * x = (col + 0.5) * res, y = (row + 0.5) * res (the very floats Grid.point_of computes), and the
 * polyline's length, summed from the start. */
static PyObject *py_points_of(PyObject *self, PyObject *args) {
    PyObject *cells;
    double res;
    if (!PyArg_ParseTuple(args, "Od:points_of", &cells, &res)) return NULL;
    PyObject *seq = PySequence_Fast(cells, "cells must be a sequence of (row, col) pairs");
    if (!seq) return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    PyObject **items = PySequence_Fast_ITEMS(seq);
    PyObject *pts = PyTuple_New(n);
    if (!pts) {
        Py_DECREF(seq);
        return NULL;
    }
    double length = 0.0, px = 0.0, py = 0.0;
    for (Py_ssize_t k = 0; k < n; k++) {
        Py_ssize_t i, j;
        if (!PyArg_ParseTuple(items[k], "nn:points_of", &i, &j)) {
            Py_DECREF(pts);
            Py_DECREF(seq);
            return NULL;
        }
        double x = ((double)j + 0.5) * res, y = ((double)i + 0.5) * res;
        if (k) length += hypot(x - px, y - py);
        px = x;
        py = y;
        PyObject *pt = Py_BuildValue("(dd)", x, y);
        if (!pt) {
            Py_DECREF(pts);
            Py_DECREF(seq);
            return NULL;
        }
        PyTuple_SET_ITEM(pts, k, pt);
    }
    Py_DECREF(seq);
    return Py_BuildValue("(Nd)", pts, length);
}

/* ---------------------------------------------------------------- module */

static PyMethodDef methods[] = {
    {"dijkstra", py_dijkstra, METH_VARARGS,
     "dijkstra(width, nbr, edge_of, step, closed, cost, edge_w, sources, dist, pred[, theta, acc[, i0, j0, bh, bw]])"
     " -> settled cells"},
    {"nearest", py_nearest, METH_VARARGS,
     "nearest(width, nbr, edge_of, step, closed, cost, edge_w, goals, start, landmarks, active, node_of, scale)"
     " -> None | (cost, [(row, col) from start to goal])"},
    {"component", py_component, METH_VARARGS, "component(width, mask, start, out) -> cells"},
    {"path_to", py_path_to, METH_VARARGS,
     "path_to(width, pred, cell[, i0, j0]) -> [(row, col) from the source to cell, shifted by (i0, j0)]"},
    {"points_of", py_points_of, METH_VARARGS,
     "points_of(cells, res) -> (((x, y) cell centres), polyline length)"},
    {"meet_points", py_meet_points, METH_VARARGS,
     "meet_points(width, acc, diff, side, out) -> marked cells (around's meet points)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_astar",
    "Compiled grid searches (Dijkstra, backward ALT A*, flood fill) for skills.planning.search.", -1, methods,
};

PyMODINIT_FUNC PyInit__astar(void) {
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    PyObject *u = PyFloat_FromDouble(UNREACHABLE);
    if (!u || PyModule_AddObject(m, "UNREACHABLE", u) < 0) {
        Py_XDECREF(u);
        Py_DECREF(m);
        return NULL;
    }
    if (PyModule_AddIntConstant(m, "ABI", ABI) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
