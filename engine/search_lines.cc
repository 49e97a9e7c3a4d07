#include "engine/search_lines.h"

namespace gestalt {

void SearchLineStore::Reserve(std::size_t capacity) {
  line_.reserve(capacity);
  drawn_.reserve(capacity);
  limit_.reserve(capacity);
  owner_type_.reserve(capacity);
  owner_.reserve(capacity);
  kind_.reserve(capacity);
}

void SearchLineStore::Clear() {
  line_.clear();
  drawn_.clear();
  limit_.clear();
  owner_type_.clear();
  owner_.clear();
  kind_.clear();
}

SearchLineId SearchLineStore::Append(OwnerType owner_type, uint32_t owner, SearchKind kind,
                                     DenseLine line, int32_t limit) {
  const SearchLineId id(Size());
  line_.push_back(line);
  drawn_.push_back(0);
  limit_.push_back(limit);
  owner_type_.push_back(owner_type);
  owner_.push_back(owner);
  kind_.push_back(kind);
  return id;
}

std::vector<std::size_t> SearchLineStore::ColumnSizes() const {
  return {line_.size(),       drawn_.size(), limit_.size(),
          owner_type_.size(), owner_.size(), kind_.size()};
}

}  // namespace gestalt
