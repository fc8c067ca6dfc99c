// Stored networks, in two formats:
//  - the dissertation's network description file (its appendix): a text file
//    with labelled lines. It carries inputs, hidden size, outputs, weights and
//    per-node transfer functions only. Its header line reads "Transfer
//    function (0-discrete, 1-linear, 2-discrete)"; the second "discrete" is
//    the dissertation's typo for sigmoid (§3.4 defines 2 = sigmoid), kept verbatim so
//    files stay byte-identical, and the per-node list is what counts.
//  - shoal's Protobuf format (idl/proto/shoal/network.proto), binary (.pb) or text
//    (.txtpb), which adds history, output kind, clamping ranges and provenance.
//
// Loading throws std::runtime_error with a one-line message
// "FILE:LINE: what was expected"; saving is atomic (temporary + rename).
#pragma once

#include <string>

#include "common/nn/network.h"
#include "idl/proto/shoal/network.pb.h"

namespace shoal::nn {

// The two header values of the dissertation's format that the network does not use.
struct DissertationFileInfo {
  int network_id = 0;
  int transfer_header = 0;
};

struct NetworkRecord {
  Network network;
  Provenance provenance;
  DissertationFileInfo text_info;
};

enum class NetworkFormat { kDissertationText, kProtoBinary, kProtoText };

// Format from the file name: .pb -> binary proto, .txtpb/.textpb -> text
// proto, anything else -> the dissertation's text format.
NetworkFormat FormatForPath(const std::string& path);

// Parses the dissertation's format. Shape fields the format lacks (history, output
// kind, ranges) come from `defaults`. `path` is only used in messages.
NetworkRecord ParseDissertationNetwork(const std::string& text, const std::string& path,
                               const NetworkShape& defaults = {});
// Writes the dissertation's format. Weights print as %f (as McDowell's do) when that
// reads back to the same double, else with 17 significant digits, so that
// file -> network -> file and network -> file -> network are both exact.
std::string FormatDissertationNetwork(const Network& net, const DissertationFileInfo& info);

proto::Network ToProto(const Network& net, const Provenance& prov);
// Throws std::runtime_error "PATH: field: expected ..." on a bad message.
NetworkRecord FromProto(const proto::Network& msg, const std::string& path);

NetworkRecord LoadNetwork(const std::string& path, const NetworkShape& text_defaults = {});
void SaveNetwork(const std::string& path, const Network& net, const Provenance& prov,
                 const DissertationFileInfo& info = {});

}  // namespace shoal::nn
