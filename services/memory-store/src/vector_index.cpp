// The only translation unit that includes hnswlib (it defines non-inline functions: P10).
#include "nadine/memory/vector_index.h"

#include <fcntl.h>
#include <pthread.h>
#include <hnswlib/hnswlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <mutex>
#include <shared_mutex>
#include <unordered_map>

#include "nadine/memory/sha256.h"

namespace nadine::memory {
namespace {

// glibc's default rwlock (behind std::shared_mutex) prefers readers: a steady stream of searches
// starves addPoint forever. Writers go first here.
class WriterFirstSharedMutex {
 public:
  WriterFirstSharedMutex() {
    pthread_rwlockattr_t attr;
    pthread_rwlockattr_init(&attr);
    pthread_rwlockattr_setkind_np(&attr, PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP);
    pthread_rwlock_init(&lock_, &attr);
    pthread_rwlockattr_destroy(&attr);
  }
  ~WriterFirstSharedMutex() { pthread_rwlock_destroy(&lock_); }
  WriterFirstSharedMutex(const WriterFirstSharedMutex&) = delete;
  WriterFirstSharedMutex& operator=(const WriterFirstSharedMutex&) = delete;
  void lock() { pthread_rwlock_wrlock(&lock_); }
  void unlock() { pthread_rwlock_unlock(&lock_); }
  void lock_shared() { pthread_rwlock_rdlock(&lock_); }
  void unlock_shared() { pthread_rwlock_unlock(&lock_); }

 private:
  pthread_rwlock_t lock_;
};

constexpr char kFlatMagic[8] = {'N', 'D', 'V', 'F', 'L', 'A', 'T', '1'};

std::vector<VectorHit> from_heap(std::priority_queue<std::pair<float, hnswlib::labeltype>> heap) {
  std::vector<VectorHit> hits(heap.size());
  for (std::size_t i = heap.size(); i-- > 0;) {
    hits[i] = VectorHit{heap.top().second, 1.0f - heap.top().first};
    heap.pop();
  }
  return hits;
}

}  // namespace

Status fsync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return make_error(ErrorCode::kIo, "cannot open " + path.string() + " for fsync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return make_error(ErrorCode::kIo, "fsync failed on " + path.string());
  return {};
}

Status fsync_directory(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return make_error(ErrorCode::kIo, "cannot open directory " + dir.string());
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return make_error(ErrorCode::kIo, "fsync failed on directory " + dir.string());
  return {};
}

struct VectorIndex::Impl {
  explicit Impl(int dim) : space(dim), dist(space.get_dist_func()), dist_param(space.get_dist_func_param()) {}

  hnswlib::InnerProductSpace space;
  hnswlib::DISTFUNC<float> dist;
  void* dist_param;
  mutable WriterFirstSharedMutex mutex;
  // Flat mode: rows of dim floats, their labels, and where each label sits.
  std::vector<float> flat;
  std::vector<std::uint64_t> flat_labels;
  std::unordered_map<std::uint64_t, std::size_t> flat_slot;
  // HNSW mode.
  std::unique_ptr<hnswlib::HierarchicalNSW<float>> hnsw;
  std::uint64_t max_label = 0;

  float distance(const float* a, const float* b) const {
    return dist(a, b, dist_param);
  }
};

VectorIndex::VectorIndex(Options options) : options_(options), impl_(std::make_unique<Impl>(options.dim)) {}
VectorIndex::~VectorIndex() = default;

namespace {

std::unique_ptr<hnswlib::HierarchicalNSW<float>> new_hnsw(hnswlib::InnerProductSpace& space,
                                                           const VectorIndex::Options& o, std::size_t capacity) {
  auto index = std::make_unique<hnswlib::HierarchicalNSW<float>>(&space, std::max<std::size_t>(capacity, 64), o.m,
                                                                 o.ef_construction, /*random_seed=*/100);
  index->setEf(std::max<std::size_t>(o.ef_search, 64));
  return index;
}

}  // namespace

Status VectorIndex::upsert(std::uint64_t label, const std::vector<float>& vector) {
  if (static_cast<int>(vector.size()) != options_.dim) {
    return make_error(ErrorCode::kInvalidArgument, "vector of dimension " + std::to_string(vector.size()) +
                                                       " for an index of dimension " + std::to_string(options_.dim));
  }
  std::unique_lock lock(impl_->mutex);
  auto& im = *impl_;
  im.max_label = std::max(im.max_label, label);
  if (!im.hnsw) {
    auto it = im.flat_slot.find(label);
    if (it != im.flat_slot.end()) {
      std::copy(vector.begin(), vector.end(), im.flat.begin() + it->second * options_.dim);
      return {};
    }
    if (im.flat_labels.size() + 1 < options_.hnsw_threshold || options_.hnsw_threshold == static_cast<std::size_t>(-1)) {
      im.flat_slot[label] = im.flat_labels.size();
      im.flat_labels.push_back(label);
      im.flat.insert(im.flat.end(), vector.begin(), vector.end());
      return {};
    }
    // Crossing the threshold: move everything into an HNSW graph.
    auto graph = new_hnsw(im.space, options_, (im.flat_labels.size() + 1) * 2);
    try {
      for (std::size_t i = 0; i < im.flat_labels.size(); ++i)
        graph->addPoint(im.flat.data() + i * options_.dim, im.flat_labels[i]);
    } catch (const std::exception& e) {
      return make_error(ErrorCode::kInternal, std::string("HNSW build failed: ") + e.what());
    }
    im.hnsw = std::move(graph);
    im.flat.clear();
    im.flat.shrink_to_fit();
    im.flat_labels.clear();
    im.flat_slot.clear();
  }
  try {
    auto& g = *im.hnsw;
    if (g.label_lookup_.find(label) == g.label_lookup_.end() && g.cur_element_count + 1 > g.max_elements_ * 9 / 10) {
      g.resizeIndex(std::max<std::size_t>(g.max_elements_ * 2, 64));
    }
    const bool was_deleted = [&] {
      auto found = g.label_lookup_.find(label);
      return found != g.label_lookup_.end() && g.isMarkedDeleted(found->second);
    }();
    g.addPoint(vector.data(), label);  // an existing label is updated in place and unmarked
    if (was_deleted && g.num_deleted_ > 0) {
      // 0.6.2 unmarks without touching the counter in some paths; keep it honest.
      std::size_t deleted = 0;
      for (std::size_t i = 0; i < g.cur_element_count; ++i) deleted += g.isMarkedDeleted(i) ? 1 : 0;
      g.num_deleted_ = deleted;
    }
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kInternal, std::string("HNSW addPoint failed: ") + e.what());
  }
  return {};
}

bool VectorIndex::remove(std::uint64_t label) {
  std::unique_lock lock(impl_->mutex);
  auto& im = *impl_;
  if (!im.hnsw) {
    auto it = im.flat_slot.find(label);
    if (it == im.flat_slot.end()) return false;
    const std::size_t slot = it->second;
    const std::size_t last = im.flat_labels.size() - 1;
    if (slot != last) {
      std::copy(im.flat.begin() + last * options_.dim, im.flat.begin() + (last + 1) * options_.dim,
                im.flat.begin() + slot * options_.dim);
      im.flat_labels[slot] = im.flat_labels[last];
      im.flat_slot[im.flat_labels[slot]] = slot;
    }
    im.flat.resize(last * options_.dim);
    im.flat_labels.pop_back();
    im.flat_slot.erase(label);
    return true;
  }
  auto& g = *im.hnsw;
  auto found = g.label_lookup_.find(label);
  if (found == g.label_lookup_.end() || g.isMarkedDeleted(found->second)) return false;
  g.markDelete(label);
  if (g.cur_element_count > 0 &&
      static_cast<double>(g.num_deleted_) / static_cast<double>(g.cur_element_count) > options_.compact_ratio) {
    // Compaction: deleted nodes keep their memory and slow searches down; rebuild from live ones.
    const std::size_t live = g.cur_element_count - g.num_deleted_;
    auto fresh = new_hnsw(im.space, options_, live * 2);
    for (std::size_t i = 0; i < g.cur_element_count; ++i) {
      if (g.isMarkedDeleted(i)) continue;
      fresh->addPoint(g.getDataByInternalId(i), g.getExternalLabel(i));
    }
    im.hnsw = std::move(fresh);
  }
  return true;
}

std::vector<VectorHit> VectorIndex::search(const float* query, std::size_t k) const {
  if (k == 0) return {};
  std::shared_lock lock(impl_->mutex);
  const auto& im = *impl_;
  if (!im.hnsw) {
    std::priority_queue<std::pair<float, hnswlib::labeltype>> heap;
    for (std::size_t i = 0; i < im.flat_labels.size(); ++i) {
      const float d = im.distance(query, im.flat.data() + i * options_.dim);
      if (heap.size() < k) {
        heap.emplace(d, im.flat_labels[i]);
      } else if (d < heap.top().first) {
        heap.pop();
        heap.emplace(d, im.flat_labels[i]);
      }
    }
    return from_heap(std::move(heap));
  }
  if (im.hnsw->cur_element_count == im.hnsw->num_deleted_) return {};
  return from_heap(im.hnsw->searchKnn(query, k));
}

std::vector<VectorHit> VectorIndex::exact_search(const float* query, std::size_t k) const {
  std::shared_lock lock(impl_->mutex);
  const auto& im = *impl_;
  if (!im.hnsw) {
    lock.unlock();
    return search(query, k);
  }
  std::priority_queue<std::pair<float, hnswlib::labeltype>> heap;
  const auto& g = *im.hnsw;
  for (std::size_t i = 0; i < g.cur_element_count; ++i) {
    if (g.isMarkedDeleted(i)) continue;
    const float d = im.distance(query, reinterpret_cast<const float*>(g.getDataByInternalId(i)));
    if (heap.size() < k) {
      heap.emplace(d, g.getExternalLabel(i));
    } else if (d < heap.top().first) {
      heap.pop();
      heap.emplace(d, g.getExternalLabel(i));
    }
  }
  return from_heap(std::move(heap));
}

std::size_t VectorIndex::size() const {
  std::shared_lock lock(impl_->mutex);
  if (!impl_->hnsw) return impl_->flat_labels.size();
  return impl_->hnsw->cur_element_count - impl_->hnsw->num_deleted_;
}

bool VectorIndex::uses_hnsw() const {
  std::shared_lock lock(impl_->mutex);
  return impl_->hnsw != nullptr;
}

std::uint64_t VectorIndex::max_label() const {
  std::shared_lock lock(impl_->mutex);
  return impl_->max_label;
}

std::vector<std::uint64_t> VectorIndex::labels() const {
  std::shared_lock lock(impl_->mutex);
  if (!impl_->hnsw) return impl_->flat_labels;
  std::vector<std::uint64_t> out;
  const auto& g = *impl_->hnsw;
  for (std::size_t i = 0; i < g.cur_element_count; ++i)
    if (!g.isMarkedDeleted(i)) out.push_back(g.getExternalLabel(i));
  return out;
}

std::size_t VectorIndex::memory_bytes() const {
  std::shared_lock lock(impl_->mutex);
  if (!impl_->hnsw) return impl_->flat.capacity() * sizeof(float) + impl_->flat_labels.capacity() * 8 +
                           impl_->flat_slot.size() * 32;
  const auto& g = *impl_->hnsw;
  std::size_t bytes = g.max_elements_ * g.size_data_per_element_;
  for (std::size_t i = 0; i < g.cur_element_count; ++i)
    if (g.element_levels_[i] > 0) bytes += g.size_links_per_element_ * g.element_levels_[i];
  return bytes + g.label_lookup_.size() * 32;
}

std::string VectorIndex::file_extension() const { return uses_hnsw() ? ".hnsw" : ".flat"; }

Result<std::string> VectorIndex::save(const std::filesystem::path& path) const {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::shared_lock lock(impl_->mutex);
    const auto& im = *impl_;
    if (im.hnsw) {
      im.hnsw->saveIndex(tmp.string());  // no error reporting inside hnswlib: checked below
    } else {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      const std::uint32_t dim = static_cast<std::uint32_t>(options_.dim);
      const std::uint64_t count = im.flat_labels.size();
      out.write(kFlatMagic, sizeof kFlatMagic);
      out.write(reinterpret_cast<const char*>(&dim), sizeof dim);
      out.write(reinterpret_cast<const char*>(&count), sizeof count);
      out.write(reinterpret_cast<const char*>(&im.max_label), sizeof im.max_label);
      out.write(reinterpret_cast<const char*>(im.flat_labels.data()), static_cast<std::streamsize>(count * 8));
      out.write(reinterpret_cast<const char*>(im.flat.data()), static_cast<std::streamsize>(im.flat.size() * 4));
      out.flush();
      if (!out) return make_error(ErrorCode::kIo, "writing " + tmp.string() + " failed");
    }
  }
  std::error_code ec;
  if (std::filesystem::file_size(tmp, ec) == 0 || ec)
    return make_error(ErrorCode::kIo, "snapshot " + tmp.string() + " was not written");
  if (auto s = fsync_file(tmp); !s) return s.error();
  auto digest = sha256_file(tmp);
  if (!digest) return digest.error();
  std::filesystem::rename(tmp, path, ec);
  if (ec) return make_error(ErrorCode::kIo, "rename " + tmp.string() + ": " + ec.message());
  if (auto s = fsync_directory(path.parent_path().empty() ? "." : path.parent_path()); !s) return s.error();
  return digest;
}

Result<std::unique_ptr<VectorIndex>> VectorIndex::load(const std::filesystem::path& path, Options options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, "index file " + path.string() + " is missing");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  auto index = std::make_unique<VectorIndex>(options);
  auto& im = *index->impl_;
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(options.dim) * 4;
  if (path.extension() == ".flat") {
    char magic[8];
    std::uint32_t dim = 0;
    std::uint64_t count = 0, max_label = 0;
    in.read(magic, 8);
    in.read(reinterpret_cast<char*>(&dim), 4);
    in.read(reinterpret_cast<char*>(&count), 8);
    in.read(reinterpret_cast<char*>(&max_label), 8);
    if (!in || std::memcmp(magic, kFlatMagic, 8) != 0)
      return make_error(ErrorCode::kMalformed, path.string() + " is not a flat index file");
    if (static_cast<int>(dim) != options.dim)
      return make_error(ErrorCode::kMalformed, path.string() + " has dimension " + std::to_string(dim));
    if (file_size != 28 + count * (8 + row_bytes))
      return make_error(ErrorCode::kMalformed, path.string() + " has the wrong size for " + std::to_string(count) + " vectors");
    im.flat_labels.resize(count);
    im.flat.resize(count * options.dim);
    in.read(reinterpret_cast<char*>(im.flat_labels.data()), static_cast<std::streamsize>(count * 8));
    in.read(reinterpret_cast<char*>(im.flat.data()), static_cast<std::streamsize>(count * row_bytes));
    if (!in) return make_error(ErrorCode::kMalformed, path.string() + " is truncated");
    for (std::size_t i = 0; i < count; ++i) {
      if (!im.flat_slot.emplace(im.flat_labels[i], i).second)
        return make_error(ErrorCode::kMalformed, path.string() + " holds a label twice");
      if (im.flat_labels[i] > max_label) return make_error(ErrorCode::kMalformed, path.string() + " has a bad max label");
    }
    im.max_label = max_label;
    return index;
  }
  // HNSW: validate the header against the expected geometry before hnswlib trusts it.
  struct Header {
    std::size_t offset_level0, max_elements, count, size_per_element, label_offset, offset_data;
    int max_level;
    unsigned int enterpoint;
    std::size_t max_m, max_m0, m;
    double mult;
    std::size_t ef_construction;
  } h{};
  in.read(reinterpret_cast<char*>(&h.offset_level0), 8);
  in.read(reinterpret_cast<char*>(&h.max_elements), 8);
  in.read(reinterpret_cast<char*>(&h.count), 8);
  in.read(reinterpret_cast<char*>(&h.size_per_element), 8);
  in.read(reinterpret_cast<char*>(&h.label_offset), 8);
  in.read(reinterpret_cast<char*>(&h.offset_data), 8);
  in.read(reinterpret_cast<char*>(&h.max_level), 4);
  in.read(reinterpret_cast<char*>(&h.enterpoint), 4);
  in.read(reinterpret_cast<char*>(&h.max_m), 8);
  in.read(reinterpret_cast<char*>(&h.max_m0), 8);
  in.read(reinterpret_cast<char*>(&h.m), 8);
  in.read(reinterpret_cast<char*>(&h.mult), 8);
  in.read(reinterpret_cast<char*>(&h.ef_construction), 8);
  if (!in) return make_error(ErrorCode::kMalformed, path.string() + " is too short for an HNSW index");
  const std::size_t links0 = h.max_m0 * 4 + 4;
  const bool geometry_ok = h.offset_level0 == 0 && h.max_m0 == 2 * h.m && h.max_m == h.m && h.m > 0 && h.m < 1024 &&
                           h.offset_data == links0 && h.label_offset == links0 + row_bytes &&
                           h.size_per_element == links0 + row_bytes + 8 && h.count <= h.max_elements &&
                           h.count * h.size_per_element <= file_size && h.max_level >= -1 && h.max_level < 64 &&
                           (h.count == 0 || h.enterpoint < h.count);
  if (!geometry_ok) return make_error(ErrorCode::kMalformed, path.string() + " has an HNSW header that does not fit dim " +
                                                                 std::to_string(options.dim));
  in.close();
  try {
    auto graph = std::make_unique<hnswlib::HierarchicalNSW<float>>(&im.space, path.string(), false,
                                                                   std::max<std::size_t>(h.count * 2, 64));
    graph->setEf(std::max<std::size_t>(options.ef_search, 64));
    for (std::size_t i = 0; i < graph->cur_element_count; ++i)
      im.max_label = std::max<std::uint64_t>(im.max_label, graph->getExternalLabel(i));
    // The loading constructor of 0.6.2 leaves num_deleted_ uninitialised before counting into it.
    graph->num_deleted_ = 0;
    for (std::size_t i = 0; i < graph->cur_element_count; ++i) graph->num_deleted_ += graph->isMarkedDeleted(i) ? 1 : 0;
    if (graph->label_lookup_.size() != graph->cur_element_count)
      return make_error(ErrorCode::kMalformed, path.string() + " holds a label twice");
    im.hnsw = std::move(graph);
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kMalformed, path.string() + ": " + e.what());
  }
  return index;
}

}  // namespace nadine::memory
