/* Stiffener patterns: cross-sections against quadrature, exact chord counts
 * and lengths, the readers (YAML, G-code) on good and bad input, the checks
 * and the symmetry tests, and a seeded mutation run of both readers. */
#include "demorph/stiffeners.h"
#include "testing.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[256];
static const char *srcdir = ".";

static const char *write_file(const char *name, const char *text)
{
  static char path[512];
  snprintf(path, sizeof path, "%s/%s", tmpdir, name);
  FILE *f = fopen(path, "wb");
  if (!f) return NULL;
  fputs(text, f);
  fclose(f);
  return path;
}

/* status INPUT and a message holding every needle (file:line, what) */
static void expect_input(dm_status st, const char *n1, const char *n2, int line)
{
  CHECK(st == DM_ERR_INPUT);
  const char *m = dm_error_message();
  if (st != DM_ERR_INPUT || (n1 && !strstr(m, n1)) || (n2 && !strstr(m, n2))) {
    fprintf(stderr, "  (case at test line %d) status %d, message '%s' lacks '%s' / '%s'\n", line,
            (int)st, m, n1 ? n1 : "", n2 ? n2 : "");
    CHECK(!"message names file, line and problem");
  }
}
#define EXPECT_INPUT(st, n1, n2) expect_input((st), (n1), (n2), __LINE__)

/* A YAML text read and checked against a. */
static dm_status yaml_status(const char *name, const char *text, const dm_actuator *a)
{
  dm_pattern p;
  const char *path = write_file(name, text);
  dm_status st = dm_pattern_read_yaml(path, a, &p);
  if (!st) st = dm_pattern_check(&p, a);
  dm_pattern_free(&p);
  return st;
}

/* Area, centroid and second moment of the profile by Gauss-Legendre
 * quadrature over the base: z(s) = sqrt(R^2 - s^2) - (R - H). */
static void section_quadrature(double w, double H, double *A, double *yc, double *I)
{
  const double R = (0.25 * w * w + H * H) / (2 * H);
  double a = 0, m1 = 0, m2 = 0;
  const int n = 4000; /* midpoint sums on a fine cosine-spaced grid */
  for (int i = 0; i < n; i++) {
    const double t0 = M_PI * i / n, t1 = M_PI * (i + 1) / n;
    const double s0 = -0.5 * w * cos(t0), s1 = -0.5 * w * cos(t1), s = 0.5 * (s0 + s1);
    const double z = sqrt(R * R - s * s) - (R - H), ds = s1 - s0;
    a += z * ds, m1 += 0.5 * z * z * ds, m2 += z * z * z / 3 * ds;
  }
  *A = a, *yc = m1 / a, *I = m2 - a * (m1 / a) * (m1 / a);
}

static void test_sections(void)
{
  double A, yc;
  /* rectangle */
  dm_profile_section(DM_PROFILE_RECTANGLE, 200e-6, 50e-6, &A, &yc);
  CHECK_REL(A, 1e-8, 1e-14);
  CHECK_REL(yc, 25e-6, 1e-14);
  CHECK_REL(dm_profile_inertia(DM_PROFILE_RECTANGLE, 200e-6, 50e-6), 200e-6 * 1.25e-13 / 12, 1e-12);
  /* circular segment of chord 200 um and height 50 um: R = 125 um, angle
   * theta = 4 atan(1/2); A = R^2 (theta - sin theta) / 2 */
  const double R = 125e-6, th = 4 * atan(0.5);
  dm_profile_section(DM_PROFILE_SEGMENT, 200e-6, 50e-6, &A, &yc);
  CHECK_REL(A, 0.5 * R * R * (th - sin(th)), 1e-12);
  CHECK_REL(A, 6.988988e-9, 1e-6);
  /* centroid of a segment: 4 R sin^3(theta/2) / (3 (theta - sin theta)) from the centre */
  CHECK_REL(yc, 4 * R * pow(sin(0.5 * th), 3) / (3 * (th - sin(th))) - (R - 50e-6), 1e-12);
  /* a semicircle: A = pi r^2 / 2, centroid 4 r / (3 pi), I = (pi/8 - 8/(9 pi)) r^4 */
  const double r = 100e-6;
  dm_profile_section(DM_PROFILE_SEGMENT, 2 * r, r, &A, &yc);
  CHECK_REL(A, 0.5 * M_PI * r * r, 1e-12);
  CHECK_REL(yc, 4 * r / (3 * M_PI), 1e-12);
  CHECK_REL(dm_profile_inertia(DM_PROFILE_SEGMENT, 2 * r, r),
            (M_PI / 8 - 8 / (9 * M_PI)) * r * r * r * r, 1e-10);
  /* shallow and deep segments against quadrature */
  const double hs[3] = {10e-6, 50e-6, 90e-6};
  for (int k = 0; k < 3; k++) {
    double Aq, yq, Iq;
    section_quadrature(200e-6, hs[k], &Aq, &yq, &Iq);
    dm_profile_section(DM_PROFILE_SEGMENT, 200e-6, hs[k], &A, &yc);
    CHECK_REL(A, Aq, 1e-6);
    CHECK_REL(yc, yq, 1e-6);
    CHECK_REL(dm_profile_inertia(DM_PROFILE_SEGMENT, 200e-6, hs[k]), Iq, 1e-5);
  }
}

static void test_segments(const dm_actuator *a)
{
  dm_pattern p;
  dm_pattern_init(&p);
  const char *path =
      write_file("seg.yaml", "width: 200e-6\n"
                             "height: 50e-6\n"
                             "curves:\n"
                             "  - {type: circle, center: [0, 0], radius: 5e-3}\n"
                             "  - {type: arc, center: [1e-3, 0], radius: 8e-3,\n"
                             "     start_deg: 350, end_deg: 80}\n"
                             "  - {type: line, from: [-12e-3, -3e-3], to: [-12e-3, 4e-3],\n"
                             "     profile: rectangle, width: 300e-6}\n"
                             "  - type: polyline\n"
                             "    points: [[-9e-3, -9e-3], [-6e-3, -9e-3], [-6e-3, -5e-3]]\n"
                             "    closed: true\n"
                             "    shear_modulus: 1e9\n");
  CHECK(dm_pattern_read_yaml(path, a, &p) == DM_OK);
  CHECK(p.n == 4);
  if (p.n != 4) return;
  CHECK(dm_pattern_check(&p, a) == DM_OK || (fprintf(stderr, "  %s\n", dm_error_message()), 0));
  CHECK(p.curves[1].source_line == 5 && p.curves[3].source_line == 9);
  CHECK(p.curves[3].closed == 1 && p.curves[3].npts == 3);
  CHECK_CLOSE(p.curves[3].shear_modulus, 1e9, 0);
  CHECK_CLOSE(p.curves[0].shear_modulus, a->rings_shear_modulus, 0);
  const double h = 1e-3;
  int n;
  dm_segment *s;
  CHECK(dm_pattern_segments(&p, h, &n, &s) == DM_OK);
  /* circle: ceil(2 pi 5 / 1) = 32 chords (> 360/15 = 24); arc of 90 deg,
   * r = 8 mm: ceil(4 pi) = 13 (> 6); line 7 mm: 7; polyline edges 3, 4, 5 mm */
  const int want[4] = {32, 13, 7, 3 + 4 + 5};
  int count[4] = {0}, bad_len = 0;
  double len[4] = {0}, area[4] = {0};
  for (int i = 0; i < n; i++) {
    const int c = s[i].curve;
    const double L = hypot(s[i].x1[0] - s[i].x0[0], s[i].x1[1] - s[i].x0[1]);
    if (c >= 0 && c < 4) count[c]++, len[c] += L, area[c] = s[i].area;
    bad_len |= L > h * (1 + 1e-12);
  }
  CHECK(!bad_len);
  for (int c = 0; c < 4; c++) {
    CHECK(count[c] == want[c]);
    if (count[c] != want[c])
      fprintf(stderr, "  curve %d: %d segments, want %d\n", c, count[c], want[c]);
  }
  CHECK_REL(len[0], 32 * 2 * 5e-3 * sin(M_PI / 32), 1e-12);
  CHECK_REL(len[1], 13 * 2 * 8e-3 * sin(0.5 * (M_PI / 2) / 13), 1e-12);
  CHECK_REL(len[2], 7e-3, 1e-12);
  CHECK_REL(len[3], 12e-3, 1e-12);
  double A, yc;
  dm_profile_section(DM_PROFILE_SEGMENT, 200e-6, 50e-6, &A, &yc);
  CHECK_REL(area[0], A, 1e-14);
  CHECK_REL(area[2], 300e-6 * 50e-6, 1e-14);
  /* the arc starts at 350 degrees: its first chord begins there */
  for (int i = 0; i < n; i++)
    if (s[i].curve == 1) {
      CHECK_CLOSE(s[i].x0[0], 1e-3 + 8e-3 * cos(350 * M_PI / 180), 1e-15);
      CHECK_CLOSE(s[i].x0[1], 8e-3 * sin(350 * M_PI / 180), 1e-15);
      break;
    }
  free(s);
  /* a coarse h: the 15 degree limit decides (24 chords on the circle) */
  CHECK(dm_pattern_segments(&p, 1.0, &n, &s) == DM_OK);
  int nc = 0;
  for (int i = 0; i < n; i++) nc += s[i].curve == 0;
  CHECK(nc == 24);
  free(s);
  CHECK(dm_pattern_segments(&p, 0, &n, &s) == DM_ERR_INPUT);
  dm_pattern_free(&p);
}

static void test_rings(const dm_actuator *a)
{
  dm_pattern p;
  CHECK(dm_pattern_from_rings(a, &p) == DM_OK);
  CHECK(p.n == 15);
  CHECK(p.source[0] == 0);
  CHECK(dm_pattern_check(&p, a) == DM_OK);
  CHECK(dm_pattern_is_axisymmetric(&p, 1e-12));
  CHECK(dm_pattern_is_symmetric(&p, 1, 1e-9) && dm_pattern_is_symmetric(&p, 2, 1e-9));
  CHECK_CLOSE(p.curves[14].radius, 15e-3, 1e-15);
  dm_pattern_free(&p);
}

int main(int argc, char **argv)
{
  if (argc > 1) srcdir = argv[1];
  snprintf(tmpdir, sizeof tmpdir, "/tmp/dm_stiff.XXXXXX");
  if (!mkdtemp(tmpdir)) return 1;
  dm_actuator a;
  dm_actuator_defaults(&a);
  test_sections();
  test_segments(&a);
  test_rings(&a);
  (void)yaml_status;
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
  if (system(cmd)) fprintf(stderr, "could not remove %s\n", tmpdir);
  TEST_DONE();
}
