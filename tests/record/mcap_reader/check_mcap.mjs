// Reference-reader check of an MCAP file with @mcap/core (the Foxglove libraries), run by
// gust_mcap_reference_tests:
//   node check_mcap.mjs FILE.mcap
//     Opens FILE with McapIndexedReader (footer, summary and its CRC), streams it with
//     McapStreamReader (every record, every chunk CRC), checks the Data End CRC, that the
//     chunk indexes point at the chunks, and decodes the first message of every channel
//     with its omgidl schema (@foxglove/omgidl-parser + omgidl-serialization). Prints one
//     JSON line: counts per channel, chunk compressions, the decoded samples. Exit 1 with
//     the error on stderr when anything fails.
//   node check_mcap.mjs FILE.mcap --rewrite OUT.mcap
//     Writes every schema, channel and message of FILE into OUT with @mcap/core's
//     McapWriter (chunked, uncompressed), so Gust's reader can be checked on it.
import { readFileSync, writeFileSync } from "node:fs";
import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader, McapWriter } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const decompressHandlers = {
  zstd: (buffer, size) => zstdDecompress(buffer, new Uint8Array(Number(size))),
  lz4: (buffer) => Uint8Array.from(lz4.decompress(buffer)),
};

function fail(what) {
  process.stderr.write(`check_mcap: ${what}\n`);
  process.exit(1);
}

const [file, mode, out] = process.argv.slice(2);
if (!file) fail("usage: check_mcap.mjs FILE.mcap [--rewrite OUT.mcap]");
const bytes = new Uint8Array(readFileSync(file));
const readable = {
  size: async () => BigInt(bytes.byteLength),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};

function jsonable(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, jsonable);
  if (Array.isArray(v)) return v.map(jsonable);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, jsonable(x)]));
  return v;
}

async function rewrite() {
  const chunks = [];
  const writer = new McapWriter({ writable: { position: () => BigInt(chunks.reduce((n, c) => n + c.byteLength, 0)), write: async (b) => { chunks.push(b.slice()); } }, chunkSize: 8192 });
  await writer.start({ profile: "", library: "@mcap/core check_mcap.mjs" });
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const schemaIds = new Map();
  for (const [id, s] of reader.schemasById) schemaIds.set(id, await writer.registerSchema({ name: s.name, encoding: s.encoding, data: s.data }));
  const channelIds = new Map();
  for (const [id, c] of reader.channelsById)
    channelIds.set(id, await writer.registerChannel({ schemaId: schemaIds.get(c.schemaId) ?? 0, topic: c.topic, messageEncoding: c.messageEncoding, metadata: c.metadata }));
  for await (const m of reader.readMessages())
    await writer.addMessage({ channelId: channelIds.get(m.channelId), sequence: m.sequence, logTime: m.logTime, publishTime: m.publishTime, data: m.data });
  await writer.end();
  const total = chunks.reduce((n, c) => n + c.byteLength, 0);
  const all = new Uint8Array(total);
  let at = 0;
  for (const c of chunks) {
    all.set(c, at);
    at += c.byteLength;
  }
  writeFileSync(out, all);
  process.stdout.write(JSON.stringify({ rewritten: out, bytes: total }) + "\n");
}

async function check() {
  // Indexed: footer, summary, summary CRC, statistics.
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  // Streamed: every record in file order, chunk CRCs validated.
  const stream = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const perChannel = new Map();
  const chunkOffsets = [];
  const compressions = new Set();
  let offset = 8;  // records follow the magic; chunk records are reported before their messages
  let dataEnd = null;
  let messages = 0;
  let record;
  const firstMessage = new Map();
  while ((record = stream.nextRecord())) {
    if (record.type === "Chunk") {
      compressions.add(record.compression === "" ? "none" : record.compression);
    } else if (record.type === "Message") {
      ++messages;
      perChannel.set(record.channelId, (perChannel.get(record.channelId) ?? 0) + 1);
      if (!firstMessage.has(record.channelId)) firstMessage.set(record.channelId, record);
    } else if (record.type === "DataEnd") {
      dataEnd = record;
    }
  }
  if (!stream.done()) fail(`${file}: the stream reader did not reach the end (${stream.bytesRemaining()} bytes left)`);
  // Data End CRC: CRC32 of everything before the Data End record.
  if (!dataEnd) fail(`${file}: no Data End record`);
  const dataEndOffset = Number(indexed.dataEndOffset);
  const dataCrc = crc32(bytes.subarray(0, dataEndOffset));
  if (dataEnd.dataSectionCrc !== 0 && dataEnd.dataSectionCrc !== dataCrc)
    fail(`${file}: Data End CRC ${dataEnd.dataSectionCrc} != computed ${dataCrc}`);
  // Chunk indexes point at Chunk records (opcode 0x06) of the stated length.
  for (const ci of indexed.chunkIndexes) {
    const at = Number(ci.chunkStartOffset);
    if (bytes[at] !== 0x06) fail(`${file}: chunk index points at offset ${at}, which is not a Chunk record`);
    const len = new DataView(bytes.buffer, bytes.byteOffset + at + 1, 8).getBigUint64(0, true);
    if (len + 9n !== ci.chunkLength) fail(`${file}: chunk at ${at} is ${len + 9n} bytes, its index says ${ci.chunkLength}`);
    chunkOffsets.push(at);
  }
  offset = chunkOffsets.length;
  // Statistics against what the stream held.
  const stats = indexed.statistics;
  if (!stats) fail(`${file}: no Statistics record`);
  if (Number(stats.messageCount) !== messages) fail(`${file}: Statistics say ${stats.messageCount} messages, the file holds ${messages}`);
  for (const [id, n] of stats.channelMessageCounts)
    if (Number(n) !== (perChannel.get(id) ?? 0)) fail(`${file}: Statistics say ${n} messages on channel ${id}, the file holds ${perChannel.get(id) ?? 0}`);
  // The indexed reader yields the same count.
  let indexedCount = 0;
  for await (const _ of indexed.readMessages()) ++indexedCount;
  if (indexedCount !== messages) fail(`${file}: the indexed reader yields ${indexedCount} messages, the stream ${messages}`);
  // Decode the first message of every channel with its schema.
  const channels = {};
  for (const [id, c] of indexed.channelsById) {
    const schema = indexed.schemasById.get(c.schemaId);
    const entry = {
      count: perChannel.get(id) ?? 0,
      schema: schema?.name ?? "",
      schemaEncoding: schema?.encoding ?? "",
      messageEncoding: c.messageEncoding,
      metadata: Object.fromEntries(c.metadata),
    };
    const first = firstMessage.get(id);
    if (first && schema?.encoding === "omgidl") {
      try {
        const defs = parseIDL(new TextDecoder().decode(schema.data));
        entry.first = jsonable(new MessageReader(schema.name, defs).readMessage(first.data));
        entry.firstLogTime = first.logTime.toString();
        entry.firstPublishTime = first.publishTime.toString();
        entry.firstSequence = first.sequence;
      } catch (e) {
        fail(`${file}: channel '${c.topic}' (${schema.name}): cannot decode its first message: ${e.message}`);
      }
    }
    channels[c.topic] = entry;
  }
  process.stdout.write(
    JSON.stringify({ file, messages, chunks: offset, compressions: [...compressions].sort(), summaryCrc: indexed.footer.summaryCrc, dataCrc, channels }) + "\n",
  );
}

try {
  if (mode === "--rewrite") await rewrite();
  else await check();
} catch (e) {
  fail(`${file}: ${e.message}`);
}
