#pragma once
// An external event catalogue as CSV (`POST /runs/import`, `rockdem import`): the
// header `t,x,y,z,energy`, then one row of five finite numbers per event.
#include <string>
#include <vector>

#include "store/records.hpp"

namespace rockdem::jobs {

/// Throws a 422 Problem naming each bad line ("line 3") — at most the first 20 — and nothing
/// is returned then. An empty catalogue is an error too.
std::vector<store::ImportedEvent> parse_catalogue_csv(const std::string& text);

}  // namespace rockdem::jobs
