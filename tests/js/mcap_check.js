// Reads an MCAP file with Foxglove's own readers (@mcap/core: the stream reader and the indexed
// reader), decodes every message with the schema stored in the file (@foxglove/omgidl-parser and
// -serialization), and prints one JSON object: what each reader saw, per topic.
//
//   node mcap_check.js FILE [--stream-only]
//
// --stream-only: a file cut short (a killed recorder) has no summary; only the stream reader
// applies, and it must read every complete chunk before it meets the cut.
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const zstd = require("@foxglove/wasm-zstd");

const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
};

function decoderFor(cache, schema) {
  if (!cache.has(schema.id)) {
    const text = new TextDecoder().decode(schema.data);
    cache.set(schema.id, new MessageReader(schema.name, parseIDL(text)));
  }
  return cache.get(schema.id);
}

function tally(topics, channel, schema, decoders, message) {
  const t = topics[channel.topic] || (topics[channel.topic] = {
    type: schema.name, encoding: channel.messageEncoding, count: 0, decoded: 0,
    seq_min: null, seq_max: null, header_seq: [],
  });
  t.count += 1;
  const value = decoderFor(decoders, schema).readMessage(message.data);
  t.decoded += 1;
  const seq = Number(value.header.seq);
  t.header_seq.push(seq);
  t.seq_min = t.seq_min === null ? seq : Math.min(t.seq_min, seq);
  t.seq_max = t.seq_max === null ? seq : Math.max(t.seq_max, seq);
  if (t.sample === undefined && channel.topic.endsWith("/safe_region")) {  // a keyframe
    t.sample = { mission_id: value.header.mission_id, iteration: value.iteration,
                 nx: value.grid.nx, ny: value.grid.ny };
  }
}

function finish(topics) {
  // A scout's keyframes (safe_region) and deltas (safe_region_delta) share one seq: lossless
  // means that together they fill the seq range from the first delta on (a keyframe before it
  // may come from the writer's history, long before; recording.hpp, seq_counts_samples).
  const certificate = (topic) => topic.replace(/_delta$/, "");
  const shared = {};
  for (const [topic, t] of Object.entries(topics)) {
    if (t.type !== "saegt::msg::SafeRegion" && t.type !== "saegt::msg::SafeRegionDelta") continue;
    const c = (shared[certificate(topic)] ||= { keyframes: [], deltas: [] });
    (t.type === "saegt::msg::SafeRegion" ? c.keyframes : c.deltas).push(...t.header_seq);
  }
  for (const c of Object.values(shared)) {
    const start = c.deltas.length ? Math.min(...c.deltas) : -Infinity;
    c.seqs = [...c.deltas, ...c.keyframes.filter((k) => k >= start)];
  }
  for (const [topic, t] of Object.entries(topics)) {
    // Lossless: each writer's seq goes up by one, so the distinct seqs fill the seq range
    // (per-agent topics have one writer). A sample written again with its seq (an agent repeats
    // its latest lockstep answer while no tick comes: transport::AnswerRepeater) is a duplicate,
    // counted apart.
    const distinct = new Set(t.header_seq).size;
    t.duplicates = t.count - distinct;
    const c = shared[certificate(topic)];
    if (c && (t.type === "saegt::msg::SafeRegion" || t.type === "saegt::msg::SafeRegionDelta")) {
      const all = new Set(c.seqs);
      t.lossless = Math.max(...all) - Math.min(...all) + 1 === all.size;
    } else {
      t.lossless = t.seq_max - t.seq_min + 1 === distinct;
    }
  }
  for (const t of Object.values(topics)) delete t.header_seq;
  return topics;
}

async function main() {
  const file = process.argv[2];
  const streamOnly = process.argv.includes("--stream-only");
  await zstd.isLoaded;
  const bytes = fs.readFileSync(file);
  const out = { file, size: bytes.length };

  // 1. The stream reader, record by record.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map(), channels = new Map(), decoders = new Map(), topics = {};
  const metadata = {};
  let error = null;
  try {
    for (let r; (r = stream.nextRecord()); ) {
      if (r.type === "Schema") schemas.set(r.id, r);
      else if (r.type === "Channel") channels.set(r.id, r);
      else if (r.type === "Metadata") metadata[r.name] = Object.fromEntries(r.metadata);
      else if (r.type === "Message") {
        const c = channels.get(r.channelId);
        tally(topics, c, schemas.get(c.schemaId), decoders, r);
      }
    }
  } catch (e) {
    error = String(e.message || e);
  }
  out.stream = { done: stream.done(), error, topics: finish(topics), metadata };

  // 2. The indexed reader (summary, chunk indexes, message indexes).
  if (!streamOnly) {
    const readable = {
      size: async () => BigInt(bytes.length),
      read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
    };
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    const itopics = {}, idecoders = new Map();
    for await (const m of reader.readMessages()) {
      const c = reader.channelsById.get(m.channelId);
      tally(itopics, c, reader.schemasById.get(c.schemaId), idecoders, m);
    }
    const stats = reader.statistics;
    out.indexed = {
      topics: finish(itopics),
      chunks: reader.chunkIndexes.length,
      statistics: stats && { message_count: Number(stats.messageCount),
                             channel_count: stats.channelCount },
      metadata_indexes: reader.metadataIndexes.length,
    };
  }
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((e) => {
  process.stderr.write("mcap_check: " + (e.stack || e) + "\n");
  process.exit(1);
});
