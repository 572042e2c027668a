#pragma once
// What of a store failure a client may be told: whether it is the machine's trouble, and its
// words without the store's path on disk (which stays in the log).
#include <exception>
#include <string>

#include "store/store_error.hpp"

namespace rockdem::store {

/// The disk, memory or another connection failed (full, I/O error, busy, locked, read-only,
/// cannot open): worth retrying once the machine recovers, unlike a constraint or a corrupt file.
bool store_unavailable(const StoreError& e);

/// `what()` without the leading "<path>: " ("committing a transaction: database or disk is full").
std::string without_path(const StoreError& e);

/// What a failure is recorded and shown as (a job's error, a run's reason): a store error
/// without the store's path, anything else as it says.
std::string public_reason(const std::exception& e);

}  // namespace rockdem::store
