#pragma once
// Writes what a run measured: CSV (one row per configuration), gnuplot data + script, and PNG plots.
#include <string>
#include <vector>

#include "bench/transport/harness.hpp"

namespace rangesift::bench {

struct SyncRow {
  RunResult pipeline;
  StandaloneResult standalone;
};

void write_runs_csv(const std::string& path, const std::vector<RunResult>& runs);
void write_sync_csv(const std::string& path, const std::vector<SyncRow>& rows);
// One data file per metric: rows = operators, columns = transports (gnuplot reads it directly).
void write_metric_table(const std::string& path, const std::vector<RunResult>& runs, const std::vector<Transport>& ts,
                        int max_ops, double (*metric)(const RunResult&));
// Renders the PNGs with gnuplot if it is installed; returns false (and says so) when it is not.
bool render_plots(const std::string& dir, const std::string& script);

std::string markdown_runs(const std::vector<RunResult>& runs);
std::string markdown_sync(const std::vector<SyncRow>& rows);

}  // namespace rangesift::bench
