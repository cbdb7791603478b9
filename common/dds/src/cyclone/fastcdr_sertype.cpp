#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "fastcdr_sertype.h"
#include "nadine/common/log.h"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/mh3.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>

namespace nadine::dds::cyclone {
namespace {

using eprosima::fastdds::dds::TopicDataType;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// The sertype: Cyclone's common part first, so a ddsi_sertype* is a FastCdrSertype*.
struct FastCdrSertype {
  ddsi_sertype c;
  eprosima::fastdds::dds::TypeSupport type;  // keeps the TopicDataType alive
  bool keyed = false;
  // getKey() of fastddsgen's types writes into a buffer of the TopicDataType: one caller at a time.
  std::mutex key_mutex;
};

// The serdata: the serialized sample (4-byte encapsulation header, then XCDR1), or for a key-only
// serdata received as a bare key hash, just a header. `key` is the instance's key hash (zero for
// unkeyed topics: every sample is the one instance).
struct FastCdrSerdata {
  ddsi_serdata c;
  ddsi_keyhash_t key;
  ddsi_keyhash_t key_md5;  // the key hash forced to MD5 (secured writers with protected keys ask for it)
  std::uint32_t size;      // bytes in `bytes`, header included
  unsigned char* bytes;    // malloc'ed, padded with zeros to a multiple of 4
};
static_assert(std::is_standard_layout_v<FastCdrSerdata>);

constexpr unsigned char kHeaderOnly[4] = {0x00, 0x01, 0x00, 0x00};  // CDR_LE, no options

const FastCdrSertype* sertype_of(const ddsi_sertype* type) { return reinterpret_cast<const FastCdrSertype*>(type); }
FastCdrSertype* sertype_of(ddsi_sertype* type) { return reinterpret_cast<FastCdrSertype*>(type); }
const FastCdrSerdata* serdata_of(const ddsi_serdata* d) { return reinterpret_cast<const FastCdrSerdata*>(d); }
FastCdrSerdata* serdata_of(ddsi_serdata* d) { return reinterpret_cast<FastCdrSerdata*>(d); }

extern const ddsi_serdata_ops kSerdataOps;

FastCdrSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind) {
  auto* d = static_cast<FastCdrSerdata*>(std::calloc(1, sizeof(FastCdrSerdata)));
  if (d == nullptr) return nullptr;
  ddsi_serdata_init(&d->c, type, kind);
  return d;
}

// Allocates `size` bytes (rounded up to 4 and zero-padded: the protocol sends whole words).
bool allocate_bytes(FastCdrSerdata* d, std::size_t size) {
  const std::size_t padded = (size + 3) & ~std::size_t{3};
  d->bytes = static_cast<unsigned char*>(std::malloc(std::max<std::size_t>(padded, 4)));
  if (d->bytes == nullptr) return false;
  if (padded > size) std::memset(d->bytes + size, 0, padded - size);
  d->size = static_cast<std::uint32_t>(size);
  return true;
}

void set_header_only(FastCdrSerdata* d) {
  if (allocate_bytes(d, sizeof(kHeaderOnly))) std::memcpy(d->bytes, kHeaderOnly, sizeof(kHeaderOnly));
}

void set_hash(FastCdrSerdata* d, const ddsi_sertype* type) {
  d->c.hash = sertype_of(type)->keyed ? (ddsrt_mh3(d->key.value, sizeof(d->key.value), 0) ^ type->serdata_basehash)
                                      : type->serdata_basehash;
}

void free_serdata(ddsi_serdata* dcmn) {
  FastCdrSerdata* d = serdata_of(dcmn);
  std::free(d->bytes);
  std::free(d);
}

// Wraps the serdata's bytes as a Fast DDS payload without copying; release() before it goes out
// of scope, or SerializedPayload_t frees memory it does not own.
struct BorrowedPayload {
  SerializedPayload_t payload;
  explicit BorrowedPayload(const FastCdrSerdata* d) {
    payload.data = d->bytes;
    payload.length = d->size;
    payload.max_size = d->size;
  }
  ~BorrowedPayload() {
    payload.data = nullptr;
    payload.length = payload.max_size = 0;
  }
  BorrowedPayload(const BorrowedPayload&) = delete;
  BorrowedPayload& operator=(const BorrowedPayload&) = delete;
};

// Key hashes of a sample as fastddsgen computes them (the DDSI rule: the big-endian key, MD5'd when
// it may exceed 16 bytes).
bool compute_key(const FastCdrSertype* st, void* sample, FastCdrSerdata* d) {
  InstanceHandle_t handle;
  InstanceHandle_t forced;
  std::lock_guard lock(const_cast<FastCdrSertype*>(st)->key_mutex);
  TopicDataType* type = st->type.get();
  if (!type->getKey(sample, &handle, false) || !type->getKey(sample, &forced, true)) return false;
  std::memcpy(d->key.value, handle.value, sizeof(d->key.value));
  std::memcpy(d->key_md5.value, forced.value, sizeof(d->key_md5.value));
  return true;
}

// The key of received bytes: deserialized into a scratch sample (only when the writer sent no
// key hash: Fast DDS always sends one for keyed topics, and this backend asks Cyclone writers to).
bool key_from_bytes(const FastCdrSertype* st, FastCdrSerdata* d) {
  TopicDataType* type = st->type.get();
  void* sample = type->createData();
  bool ok = false;
  {
    BorrowedPayload p(d);
    ok = type->deserialize(&p.payload, sample);
  }
  if (ok) ok = compute_key(st, sample, d);
  type->deleteData(sample);
  return ok;
}

// ------------------------------------------------------------------------------------ serdata ops

bool serdata_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  return std::memcmp(serdata_of(a)->key.value, serdata_of(b)->key.value, sizeof(ddsi_keyhash_t)) == 0;
}

std::uint32_t serdata_size(const ddsi_serdata* d) { return serdata_of(d)->size; }

// Received bytes: the fragments of one sample, copied into one buffer, then keyed.
ddsi_serdata* finish_received(FastCdrSerdata* d, const ddsi_sertype* type, const ddsi_keyhash_t* sent_key) {
  const FastCdrSertype* st = sertype_of(type);
  if (st->keyed) {
    if (sent_key != nullptr) {
      d->key = *sent_key;
    } else if (d->c.kind == SDK_DATA && key_from_bytes(st, d)) {
      // computed from the sample
    } else {
      // A key-only payload without a key hash: the key cannot be recovered from fastddsgen's types.
      free_serdata(&d->c);
      return nullptr;
    }
  }
  set_hash(d, type);
  return &d->c;
}

ddsi_serdata* serdata_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain,
                               std::size_t size) {
  FastCdrSerdata* d = new_serdata(type, kind);
  if (d == nullptr) return nullptr;
  if (!allocate_bytes(d, size)) {
    free_serdata(&d->c);
    return nullptr;
  }
  // Fragments may overlap; each adds the bytes past what is already there.
  std::uint32_t filled = 0;
  for (const nn_rdata* frag = fragchain; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 > filled && frag->min <= filled) {
      const auto* payload = reinterpret_cast<const unsigned char*>(NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag)));
      const std::uint32_t end = std::min<std::uint32_t>(frag->maxp1, static_cast<std::uint32_t>(size));
      std::memcpy(d->bytes + filled, payload + (filled - frag->min), end - filled);
      filled = end;
    }
  }
  if (filled != size) {
    free_serdata(&d->c);
    return nullptr;
  }
  return finish_received(d, type, ddsi_serdata_keyhash_from_fragchain(fragchain));
}

ddsi_serdata* serdata_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                                   const ddsrt_iovec_t* iov, std::size_t size) {
  FastCdrSerdata* d = new_serdata(type, kind);
  if (d == nullptr) return nullptr;
  if (!allocate_bytes(d, size)) {
    free_serdata(&d->c);
    return nullptr;
  }
  std::size_t filled = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && filled < size; ++i) {
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - filled);
    std::memcpy(d->bytes + filled, iov[i].iov_base, n);
    filled += n;
  }
  if (filled != size) {
    free_serdata(&d->c);
    return nullptr;
  }
  return finish_received(d, type, nullptr);
}

// A dispose or unregister that carried only the key hash (what Fast DDS sends).
ddsi_serdata* serdata_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash* keyhash) {
  FastCdrSerdata* d = new_serdata(type, SDK_KEY);
  if (d == nullptr) return nullptr;
  d->key = *keyhash;
  d->key_md5 = *keyhash;
  set_header_only(d);
  set_hash(d, type);
  return &d->c;
}

// A write (DATA) or a dispose/unregister (KEY) of a local writer. Both carry the whole sample:
// fastddsgen types have no key-only serialization; readers of both vendors identify the instance
// by the key hash sent with it.
ddsi_serdata* serdata_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample_const) {
  const FastCdrSertype* st = sertype_of(type);
  void* sample = const_cast<void*>(sample_const);  // fastddsgen's API is not const-correct
  FastCdrSerdata* d = new_serdata(type, kind);
  if (d == nullptr) return nullptr;
  TopicDataType* tdt = st->type.get();
  // Serialized straight into the serdata's buffer (the size provider is an upper bound).
  if (!allocate_bytes(d, tdt->getSerializedSizeProvider(sample)())) {
    free_serdata(&d->c);
    return nullptr;
  }
  SerializedPayload_t payload;
  payload.data = d->bytes;
  payload.max_size = d->size;
  const bool serialized = tdt->serialize(sample, &payload);
  const std::uint32_t length = payload.length;
  payload.data = nullptr;
  payload.max_size = 0;
  if (!serialized || length > d->size) {
    log::warn("Cyclone backend: cannot serialize a {}", tdt->getName());
    free_serdata(&d->c);
    return nullptr;
  }
  const std::size_t padded = (std::size_t{length} + 3) & ~std::size_t{3};
  std::memset(d->bytes + length, 0, padded - length);
  d->size = length;
  if (st->keyed && !compute_key(st, sample, d)) {
    free_serdata(&d->c);
    return nullptr;
  }
  set_hash(d, type);
  return &d->c;
}

void serdata_to_ser(const ddsi_serdata* d, std::size_t off, std::size_t sz, void* buf) {
  std::memcpy(buf, serdata_of(d)->bytes + off, sz);
}

ddsi_serdata* serdata_to_ser_ref(const ddsi_serdata* d, std::size_t off, std::size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = serdata_of(d)->bytes + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void serdata_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool serdata_to_sample(const ddsi_serdata* dcmn, void* sample, void**, void*) {
  const FastCdrSerdata* d = serdata_of(dcmn);
  if (d->c.kind != SDK_DATA) return true;  // key-only: the wrapper never hands invalid samples on
  BorrowedPayload p(d);
  return sertype_of(d->c.type)->type.get()->deserialize(&p.payload, sample);
}

// Cyclone keeps one key-only serdata per instance in its instance map: no payload is retained.
ddsi_serdata* serdata_to_untyped(const ddsi_serdata* dcmn) {
  const FastCdrSerdata* d = serdata_of(dcmn);
  FastCdrSerdata* u = new_serdata(d->c.type, SDK_KEY);
  if (u == nullptr) return nullptr;
  u->key = d->key;
  u->key_md5 = d->key_md5;
  set_header_only(u);
  u->c.hash = d->c.hash;
  return &u->c;
}

bool serdata_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) {
  return true;  // the key hash cannot be turned back into key fields; invalid samples are skipped
}

std::size_t serdata_print(const ddsi_sertype* type, const ddsi_serdata* d, char* buf, std::size_t size) {
  const int n = std::snprintf(buf, size, "%s: %u bytes of XCDR1", type->type_name, serdata_of(d)->size);
  return n < 0 ? 0 : std::min(static_cast<std::size_t>(n), size - 1);
}

void serdata_get_keyhash(const ddsi_serdata* dcmn, ddsi_keyhash* buf, bool force_md5) {
  const FastCdrSerdata* d = serdata_of(dcmn);
  *buf = force_md5 ? d->key_md5 : d->key;
}

const ddsi_serdata_ops kSerdataOps = {
    serdata_eqkey,
    serdata_size,
    serdata_from_ser,
    serdata_from_ser_iov,
    serdata_from_keyhash,
    serdata_from_sample,
    serdata_to_ser,
    serdata_to_ser_ref,
    serdata_to_ser_unref,
    serdata_to_sample,
    serdata_to_untyped,
    serdata_untyped_to_sample,
    free_serdata,
    serdata_print,
    serdata_get_keyhash,
#ifdef DDS_HAS_SHM
    nullptr,  // get_sample_size: no Iceoryx loans
    nullptr,  // from_iox_buffer
#endif
};

// ------------------------------------------------------------------------------------ sertype ops

void sertype_free(ddsi_sertype* type) {
  ddsi_sertype_fini(type);
  delete sertype_of(type);
}

// Samples are always the caller's (the wrapper reads into its own T): Cyclone never allocates,
// zeroes or frees them, which it would only do for loaned samples.
void sertype_zero_samples(const ddsi_sertype*, void*, std::size_t) {}

void sertype_realloc_samples(void** ptrs, const ddsi_sertype* type, void*, std::size_t, std::size_t count) {
  log::error("Cyclone backend: {} samples cannot be loaned", type->type_name);
  for (std::size_t i = 0; i < count; ++i) ptrs[i] = nullptr;
}

void sertype_free_samples(const ddsi_sertype*, void**, std::size_t, dds_free_op_t) {}

// Cyclone has already compared the names, key kinds and ops; one fastddsgen type per name.
bool sertype_equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }
std::uint32_t sertype_hash(const ddsi_sertype*) { return 0; }

std::size_t sertype_get_serialized_size(const ddsi_sertype* type, const void* sample) {
  return sertype_of(type)->type.get()->getSerializedSizeProvider(const_cast<void*>(sample))();
}

bool sertype_serialize_into(const ddsi_sertype* type, const void* sample, void* dst, std::size_t dst_size) {
  SerializedPayload_t payload;
  payload.data = static_cast<unsigned char*>(dst);
  payload.max_size = static_cast<std::uint32_t>(dst_size);
  const bool ok = sertype_of(type)->type.get()->serialize(const_cast<void*>(sample), &payload);
  payload.data = nullptr;
  payload.max_size = 0;
  return ok;
}

const ddsi_sertype_ops kSertypeOps = {
    ddsi_sertype_v0,
    nullptr,  // arg
    sertype_free,
    sertype_zero_samples,
    sertype_realloc_samples,
    sertype_free_samples,
    sertype_equal,
    sertype_hash,
    nullptr,  // type_id: no XTypes type information (Fast DDS 2.9 sends none either)
    nullptr,  // type_map
    nullptr,  // type_info
    nullptr,  // derive_sertype: XCDR1 only
    sertype_get_serialized_size,
    sertype_serialize_into,
};

}  // namespace

ddsi_sertype* make_sertype(const eprosima::fastdds::dds::TypeSupport& type) {
  auto* st = new FastCdrSertype();
  st->type = type;
  st->keyed = type.get()->m_isGetKeyDefined;
  // Keyed topics ask writers for the key hash: a dispose then names its instance without the key
  // fields, which fastddsgen's types cannot deserialize on their own.
  const std::uint32_t flags = st->keyed ? DDSI_SERTYPE_FLAG_REQUEST_KEYHASH : DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY;
  ddsi_sertype_init_flags(&st->c, type.get_type_name().c_str(), &kSertypeOps, &kSerdataOps, flags);
  st->c.allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return &st->c;
}

}  // namespace nadine::dds::cyclone
