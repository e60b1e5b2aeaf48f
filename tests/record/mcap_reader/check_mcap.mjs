// Reference-reader check of an MCAP file with @mcap/core (the Foxglove libraries), run by
// gust_mcap_reference_tests:
//   node check_mcap.mjs FILE.mcap
//     Opens FILE with McapIndexedReader (footer, summary and its CRC), streams it with
//     McapStreamReader (every record, every chunk CRC), checks the Data End CRC, that the
//     chunk indexes point at the chunks, and decodes the first message of every channel
//     with its omgidl schema (@foxglove/omgidl-parser + omgidl-serialization). Prints one
//     JSON line: counts per channel, chunk compressions, the decoded samples. Exit 1 with
//     the error on stderr when anything fails.
//   node check_mcap.mjs FILE.mcap --compare TOPIC EXPORT.jsonl
//     Decodes every message of channel TOPIC (file order) with its omgidl schema and
//     compares it, field by field and guided by the schema, with the same line of
//     EXPORT.jsonl (`gust_bag export FILE TOPIC --format json`): float32 to the float,
//     float64 and 64-bit integers exactly, enums by enumerator name, NaN/inf as null, the
//     log time as receive_ns. Prints one JSON line (messages and scalar fields
//     compared); exit 1 naming the message, field path and both values at the first
//     difference.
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

const [file, mode, out, exportFile] = process.argv.slice(2);
if (!file) fail("usage: check_mcap.mjs FILE.mcap [--rewrite OUT.mcap | --compare TOPIC EXPORT.jsonl]");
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

// Schema-guided comparison of one decoded message with gust_bag's JSON of it.
class Comparer {
  constructor(defs) {
    this.byName = new Map(defs.map((d) => [d.name, d]));
    this.leaves = 0;
  }
  enumValue(enumType, name) {
    const e = this.byName.get(enumType);
    const m = e?.definitions.find((d) => d.isConstant && d.name === name);
    return m === undefined ? undefined : Number(m.value);
  }
  scalar(f, exp, got, path) {
    ++this.leaves;
    const bad = (why) => `${path}: gust_bag has ${JSON.stringify(exp)}, @mcap/core decoded ${jsonable(got)}${why ? ` (${why})` : ""}`;
    if (f.enumType) {
      const v = this.enumValue(f.enumType, exp);
      if (v === undefined) return bad(`no enumerator '${exp}' in ${f.enumType}`);
      return v === Number(got) ? null : bad(`${exp} is ${v}`);
    }
    switch (f.type) {
      case "string": case "wstring": case "bool": case "boolean":
        return exp === got ? null : bad();
      case "float32": case "float":
        if (exp === null) return Number.isFinite(got) ? bad("null is NaN or inf") : null;
        return Math.fround(Number(exp)) === got ? null : bad();
      case "float64": case "double":
        if (exp === null) return Number.isFinite(got) ? bad("null is NaN or inf") : null;
        return Number(exp) === got ? null : bad();
      default:  // integers: 64-bit ones decode as BigInt
        if (typeof exp !== "number" && typeof exp !== "string") return bad("not a number");
        return BigInt(exp) === BigInt(got) ? null : bad();
    }
  }
  element(f, exp, got, path) {
    return f.isComplex ? this.struct(f.type, exp, got, path) : this.scalar(f, exp, got, path);
  }
  struct(typeName, exp, got, path) {
    const def = this.byName.get(typeName);
    if (!def) return `${path}: type ${typeName} is not in the schema`;
    if (!exp || typeof exp !== "object" || Array.isArray(exp)) return `${path}: gust_bag has ${JSON.stringify(exp)}, not a ${typeName}`;
    const fields = def.definitions.filter((d) => !d.isConstant);
    const names = fields.map((d) => d.name);
    if (JSON.stringify(Object.keys(exp)) !== JSON.stringify(names))
      return `${path}: gust_bag's fields ${JSON.stringify(Object.keys(exp))} are not the schema's ${JSON.stringify(names)}`;
    for (const f of fields) {
      const p = path ? `${path}.${f.name}` : f.name;
      const e = exp[f.name], g = got[f.name];
      if (f.isArray || f.isSequence) {
        const ga = g === undefined ? undefined : Array.from(g);
        if (!Array.isArray(e) || !ga || e.length !== ga.length)
          return `${p}: gust_bag has ${Array.isArray(e) ? e.length : "no"} items, @mcap/core decoded ${ga ? ga.length : "none"}`;
        for (let i = 0; i < e.length; ++i) {
          const r = this.element(f, e[i], ga[i], `${p}[${i}]`);
          if (r) return r;
        }
      } else {
        const r = this.element(f, e, g, p);
        if (r) return r;
      }
    }
    return null;
  }
}

async function compare(topic) {
  const indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const channel = [...indexed.channelsById.values()].find((c) => c.topic === topic);
  if (!channel) fail(`${file}: no channel '${topic}'`);
  const schema = indexed.schemasById.get(channel.schemaId);
  if (schema?.encoding !== "omgidl") fail(`${file}: channel '${topic}' has no omgidl schema`);
  const defs = parseIDL(new TextDecoder().decode(schema.data));
  const reader = new MessageReader(schema.name, defs);
  const comparer = new Comparer(defs);
  // 64-bit integers beyond 2^53 lose digits in JSON.parse: keep them as text.
  const lines = readFileSync(exportFile, "utf8").split("\n").filter((l) => l.length > 0)
    .map((l) => JSON.parse(l.replace(/([:\[,])(-?\d{16,})(?=[,\]}])/g, '$1"$2"')));
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let n = 0, record;
  while ((record = stream.nextRecord())) {
    if (record.type !== "Message" || record.channelId !== channel.id) continue;
    if (n >= lines.length) fail(`${file}: '${topic}' has more messages than the ${lines.length} lines of ${exportFile}`);
    const line = lines[n];
    if (BigInt(line.receive_ns) !== record.logTime)
      fail(`${file}: '${topic}' message ${n}: log time ${record.logTime}, gust_bag's receive_ns ${line.receive_ns}`);
    const diff = comparer.struct(schema.name, line.msg, reader.readMessage(record.data), "");
    if (diff) fail(`${file}: '${topic}' message ${n}: ${diff}`);
    ++n;
  }
  if (n !== lines.length) fail(`${file}: '${topic}' has ${n} messages, ${exportFile} ${lines.length} lines`);
  process.stdout.write(JSON.stringify({ file, topic, schema: schema.name, compared: n, fields: comparer.leaves }) + "\n");
}

try {
  if (mode === "--rewrite") await rewrite();
  else if (mode === "--compare") await compare(out);
  else await check();
} catch (e) {
  fail(`${file}: ${e.message}`);
}
