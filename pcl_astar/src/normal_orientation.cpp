/*
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_astar/core/threads.h>
#include <pcl_astar/normal_orientation.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>


#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pcl_astar {

std::string
OrientationReport::summary() const
{
  char buf[400];
  std::snprintf(buf, sizeof(buf),
                "%zu points oriented in %zu part(s) (%zu of under 10 points), %zu flipped; "
                "%.2f%% of %zu neighbour pairs still disagree; weakest outward vote %.2f; "
                "confidence %.3f",
                points, components, small_components, flipped, 100.0 * disagreement(), edges,
                weakest_sign_vote, confidence());
  std::string out = buf;
  if (duplicates > 0)
    out += "; " + std::to_string(duplicates) + " exact duplicates given their point's normal";
  return out;
}

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

inline double
dot(const Vec3& a, const Vec3& b)
{
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

/** s_ij = n_i . R(n_j), R the reflection across the bisector plane of p_i p_j. */
inline double
propagationTest(const Vec3& pi, const Vec3& ni, const Vec3& pj, const Vec3& nj)
{
  Vec3 e{pj.x - pi.x, pj.y - pi.y, pj.z - pi.z};
  const double len2 = dot(e, e);
  if (!(len2 > 0.0))
    return dot(ni, nj); // coincident points: plain agreement
  const double f = 2.0 * dot(nj, e) / len2;
  const Vec3 r{nj.x - f * e.x, nj.y - f * e.y, nj.z - f * e.z};
  return dot(ni, r);
}


} // namespace

std::vector<std::uint32_t>
mortonOrder(const float* positions, std::size_t n, int dim)
{
  if (n >= kNone)
    throw std::invalid_argument("mortonOrder: more than 4 billion points");
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  const int d = std::min(dim, 3);
  auto finite = [&](std::size_t i) {
    for (int j = 0; j < d; ++j)
      if (!std::isfinite(positions[i * dim + j]))
        return false;
    return true;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (finite(i))
      for (int j = 0; j < d; ++j) {
        lo[j] = std::min<double>(lo[j], positions[i * dim + j]);
        hi[j] = std::max<double>(hi[j], positions[i * dim + j]);
      }
  double scale = 0.0;
  for (int j = 0; j < d; ++j)
    scale = std::max(scale, hi[j] - lo[j]);
  scale = scale > 0.0 ? 2097151.0 / scale : 0.0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = ~std::uint64_t{0};
    if (finite(i)) {
      key = 0;
      std::uint64_t c[3] = {0, 0, 0};
      for (int j = 0; j < d; ++j)
        c[j] = static_cast<std::uint64_t>((positions[i * dim + j] - lo[j]) * scale);
      for (int b = 20; b >= 0; --b)
        for (int j = 0; j < 3; ++j)
          key = (key << 1) | ((c[j] >> b) & 1u);
    }
    keyed[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i)
    order[i] = keyed[i].second;
  return order;
}

OrientationReport
orientNormals(const std::vector<float>& positions,
              std::vector<float>& normals,
              int dim,
              const OrientationOptions& options,
              const std::function<void(const char*)>& progress)
{
  if (dim != 2 && dim != 3)
    throw std::invalid_argument("orientNormals: dim must be 2 or 3");
  if (positions.size() % dim != 0 || normals.size() != positions.size())
    throw std::invalid_argument(
        "orientNormals: positions and normals must hold dim floats per point, alike");
  if (options.neighbours < 1 || options.neighbours > 100)
    throw std::invalid_argument("orientNormals: neighbours must be in [1, 100]");
  if (options.hull_directions < 6 || options.hull_directions > 100000)
    throw std::invalid_argument("orientNormals: hull_directions must be in [6, 100000]");
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t total = positions.size() / dim;
  if (total >= kNone)
    throw std::invalid_argument("orientNormals: more than 4 billion points");

  OrientationReport report;
  // ---- valid points ----
  std::vector<std::uint32_t> ids; // valid point -> original index
  ids.reserve(total);
  auto point = [&](std::size_t i) {
    return Vec3{positions[i * dim], positions[i * dim + 1], dim == 3 ? positions[i * dim + 2] : 0.f};
  };
  auto normal = [&](std::size_t i) {
    return Vec3{normals[i * dim], normals[i * dim + 1], dim == 3 ? normals[i * dim + 2] : 0.f};
  };
  for (std::size_t i = 0; i < total; ++i) {
    const Vec3 p = point(i), n = normal(i);
    const bool ok = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
                    std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z) &&
                    dot(n, n) > 1e-12;
    if (ok)
      ids.push_back(static_cast<std::uint32_t>(i));
  }
  report.points = ids.size();
  report.skipped = total - ids.size();
  {
    // Work in Morton order: the neighbour search and the tree walk then stay in cache.
    std::vector<float> valid_pos(ids.size() * 3);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Vec3 p = point(ids[k]);
      valid_pos[3 * k] = static_cast<float>(p.x);
      valid_pos[3 * k + 1] = static_cast<float>(p.y);
      valid_pos[3 * k + 2] = static_cast<float>(p.z);
    }
    const std::vector<std::uint32_t> order = mortonOrder(valid_pos.data(), ids.size(), 3);
    std::vector<std::uint32_t> sorted(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k)
      sorted[k] = ids[order[k]];
    ids.swap(sorted);
  }
  const std::size_t n = ids.size();
  if (n == 0)
    return report;

  // Sign of each valid point relative to its input normal (+1 keep, -1 flip).
  std::vector<signed char> sign(n, 1);

  // ---- 1. neighbour graph ----
  if (progress)
    progress("neighbours");
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 p = point(ids[k]);
    (*cloud)[k].x = static_cast<float>(p.x);
    (*cloud)[k].y = static_cast<float>(p.y);
    (*cloud)[k].z = static_cast<float>(p.z);
  }
  const int k_nn = static_cast<int>(std::min<std::size_t>(options.neighbours + 1, n));
  std::vector<std::uint64_t> keys(n * static_cast<std::size_t>(k_nn - 1), ~std::uint64_t{0});
  if (k_nn > 1) {
    pcl::KdTreeFLANN<pcl::PointXYZ> tree(false);
    tree.setInputCloud(cloud);
#ifdef _OPENMP
    const int threads = core::resolveThreads(options.threads);
#pragma omp parallel num_threads(threads)
#endif
    {
      pcl::Indices nn;
      std::vector<float> d2;
#ifdef _OPENMP
#pragma omp for schedule(dynamic, 1024)
#endif
      for (std::int64_t ks = 0; ks < static_cast<std::int64_t>(n); ++ks) {
        const std::size_t k = static_cast<std::size_t>(ks);
        tree.nearestKSearch((*cloud)[k], k_nn, nn, d2);
        std::size_t slot = k * (k_nn - 1);
        for (const pcl::index_t j : nn) {
          if (static_cast<std::size_t>(j) == k || slot == (k + 1) * (k_nn - 1))
            continue;
          const std::uint64_t a = std::min<std::uint64_t>(k, j), b = std::max<std::uint64_t>(k, j);
          keys[slot++] = (a << 32) | b;
        }
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  while (!keys.empty() && keys.back() == ~std::uint64_t{0})
    keys.pop_back();

  // ---- 2. weights ----
  const std::size_t m = keys.size();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs(m);
  std::vector<float> weights(m);
  std::vector<float> test(m);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(core::resolveThreads(options.threads))
#endif
  for (std::int64_t es = 0; es < static_cast<std::int64_t>(m); ++es) {
    const std::size_t e = static_cast<std::size_t>(es);
    const std::uint32_t a = static_cast<std::uint32_t>(keys[e] >> 32);
    const std::uint32_t b = static_cast<std::uint32_t>(keys[e] & 0xffffffffu);
    pairs[e] = {a, b};
    const Vec3 na = normal(ids[a]), nb = normal(ids[b]);
    const double la = std::sqrt(dot(na, na)), lb = std::sqrt(dot(nb, nb));
    const Vec3 ua{na.x / la, na.y / la, na.z / la}, ub{nb.x / lb, nb.y / lb, nb.z / lb};
    const double s = propagationTest(point(ids[a]), ua, point(ids[b]), ub);
    test[e] = static_cast<float>(s);
    weights[e] = static_cast<float>(1.0 - std::min(1.0, std::abs(s)));
  }
  std::vector<std::uint64_t>().swap(keys);

  // ---- 3. minimum spanning forest and propagation ----
  if (progress)
    progress("tree");
  // Kruskal: edges by increasing weight (ties by index, so the forest is deterministic), a
  // union-find with path halving and union by size.
  std::vector<std::uint32_t> forest_edges; // edge indices into pairs
  {
    std::vector<std::uint32_t> by_weight(m);
    for (std::size_t e = 0; e < m; ++e)
      by_weight[e] = static_cast<std::uint32_t>(e);
    std::sort(by_weight.begin(), by_weight.end(), [&](std::uint32_t a, std::uint32_t b) {
      return weights[a] < weights[b] || (weights[a] == weights[b] && a < b);
    });
    std::vector<std::uint32_t> parent(n), size(n, 1);
    for (std::size_t v = 0; v < n; ++v)
      parent[v] = static_cast<std::uint32_t>(v);
    auto find = [&parent](std::uint32_t v) {
      while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
      }
      return v;
    };
    forest_edges.reserve(n);
    for (const std::uint32_t e : by_weight) {
      std::uint32_t a = find(pairs[e].first), b = find(pairs[e].second);
      if (a == b)
        continue;
      if (size[a] < size[b])
        std::swap(a, b);
      parent[b] = a;
      size[a] += size[b];
      forest_edges.push_back(e);
      if (forest_edges.size() + 1 == n)
        break;
    }
  }
  // Adjacency of the forest (CSR).
  std::vector<std::uint32_t> start(n + 1, 0), adj(2 * forest_edges.size());
  for (const std::uint32_t e : forest_edges) {
    ++start[pairs[e].first + 1];
    ++start[pairs[e].second + 1];
  }
  for (std::size_t v = 0; v < n; ++v)
    start[v + 1] += start[v];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const std::uint32_t e : forest_edges) {
      adj[fill[pairs[e].first]++] = e;
      adj[fill[pairs[e].second]++] = e;
    }
  }
  std::vector<std::uint32_t> component(n, kNone);
  std::vector<std::uint32_t> queue;
  queue.reserve(n);
  std::vector<std::uint32_t> comp_start; // members of component c: queue[comp_start[c] ..]
  for (std::uint32_t root = 0; root < n; ++root) {
    if (component[root] != kNone)
      continue;
    const std::uint32_t c = static_cast<std::uint32_t>(comp_start.size());
    comp_start.push_back(static_cast<std::uint32_t>(queue.size()));
    component[root] = c;
    queue.push_back(root);
    for (std::size_t head = comp_start.back(); head < queue.size(); ++head) {
      const std::uint32_t v = queue[head];
      for (std::uint32_t a = start[v]; a < start[v + 1]; ++a) {
        const std::uint32_t e = adj[a];
        const std::uint32_t w = pairs[e].first == v ? pairs[e].second : pairs[e].first;
        if (component[w] != kNone)
          continue;
        component[w] = c;
        // test[e] was computed on the input signs; the oriented test is sign_v*sign_w*test.
        sign[w] = static_cast<signed char>(test[e] >= 0.f ? sign[v] : -sign[v]);
        queue.push_back(w);
      }
    }
  }
  comp_start.push_back(static_cast<std::uint32_t>(queue.size()));
  const std::size_t components = comp_start.size() - 1;
  report.components = components;

  // ---- 4. outward sign per part ----
  if (progress)
    progress("signs");
  const int nd = options.hull_directions;
  std::vector<Vec3> dirs(nd);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < nd; ++k) {
    if (dim == 3) {
      const double z = 1.0 - (2.0 * k + 1.0) / nd;
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      dirs[k] = {r * std::cos(golden * k), r * std::sin(golden * k), z};
    } else {
      const double a = 2.0 * M_PI * k / nd;
      dirs[k] = {std::cos(a), std::sin(a), 0.0};
    }
  }
  std::vector<double> best(nd);
  std::vector<std::uint32_t> arg(nd);
  for (std::size_t c = 0; c < components; ++c) {
    const std::uint32_t b = comp_start[c], e = comp_start[c + 1];
    std::fill(best.begin(), best.end(), -HUGE_VAL);
    for (std::uint32_t q = b; q < e; ++q) {
      const Vec3 p = point(ids[queue[q]]);
      for (int k = 0; k < nd; ++k) {
        const double h = dot(p, dirs[k]);
        if (h > best[k]) {
          best[k] = h;
          arg[k] = queue[q];
        }
      }
    }
    double vote = 0.0, weight = 0.0;
    for (int k = 0; k < nd; ++k) {
      const Vec3 nv = normal(ids[arg[k]]);
      const double len = std::sqrt(dot(nv, nv));
      const double v = sign[arg[k]] * dot(nv, dirs[k]) / len;
      vote += v;
      weight += std::abs(v);
    }
    const std::size_t size = e - b;
    if (size < 10)
      ++report.small_components;
    else if (weight > 0.0)
      report.weakest_sign_vote = std::min(report.weakest_sign_vote, std::abs(vote) / weight);
    else
      report.weakest_sign_vote = 0.0;
    if (vote < 0.0)
      for (std::uint32_t q = b; q < e; ++q)
        sign[queue[q]] = static_cast<signed char>(-sign[queue[q]]);
  }

  // ---- report and write back ----
  for (std::size_t e = 0; e < m; ++e) {
    const float s = test[e] * sign[pairs[e].first] * sign[pairs[e].second];
    if (std::abs(s) >= 0.5f) {
      ++report.edges;
      report.disagreeing_edges += s < 0.f;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (sign[k] < 0) {
      ++report.flipped;
      for (int j = 0; j < dim; ++j)
        normals[static_cast<std::size_t>(ids[k]) * dim + j] *= -1.f;
    }
  }
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

} // namespace pcl_astar
