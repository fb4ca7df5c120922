// Reads an MCAP file the way the field's tools do and checks it, independently of roachlab's
// own reader: @mcap/core (Foxglove's reference TypeScript implementation of the format) parses the
// records, fzstd inflates the chunks, and @foxglove/omgidl-serialization decodes every message
// against the IDL schema the file carries.
//
// usage: node mcap_check.mjs FILE [--truncated]
//   Every record is read in order with McapStreamReader (chunk CRCs validated). A complete file is
//   read a second time through its summary with McapIndexedReader (statistics, chunk indexes,
//   message indexes), and both readings must hold the same messages. Every message decodes with
//   MessageReader and re-encodes with MessageWriter to the same bytes. --truncated: the file is
//   expected to end without a footer (a killed recorder); only the stream reading applies.
// Prints one JSON object: complete, chunks, messages, and per topic its count, schema and first
// and last decoded message. Exits 1 with a message on the first inconsistency.
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";

const args = process.argv.slice(2);
const file = args.find((a) => !a.startsWith("--"));
const truncated = args.includes("--truncated");
if (!file) {
  console.error("usage: node mcap_check.mjs FILE [--truncated]");
  process.exit(2);
}
const fail = (msg) => {
  console.error(`mcap_check: ${file}: ${msg}`);
  process.exit(1);
};
const decompressHandlers = {
  zstd: (data, size) => {
    const out = decompress(data);
    if (BigInt(out.byteLength) !== size) fail(`a zstd chunk inflates to ${out.byteLength}, not ${size}`);
    return out;
  },
};
const bytes = new Uint8Array(readFileSync(file));

// 1. Stream reading, record by record.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
stream.append(bytes);
const schemas = new Map();
const channels = new Map();
const streamed = [];
const opcodes = {};
let chunks = 0;
let footer = false;
for (let r; (r = stream.nextRecord()); ) {
  opcodes[r.type] = (opcodes[r.type] ?? 0) + 1;
  if (r.type === "Schema") schemas.set(r.id, r);
  else if (r.type === "Channel") channels.set(r.id, r);
  else if (r.type === "Message") streamed.push(r);
  else if (r.type === "Chunk") ++chunks;
  else if (r.type === "Footer") footer = true;
}
if (truncated && footer) fail("expected a file without a footer, found one");
if (!truncated && (!footer || !stream.done())) fail("the stream reader did not reach the footer");

// 2. Indexed reading through the summary.
let indexedCount = null;
if (!truncated) {
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  if (reader.chunkIndexes.length !== chunks)
    fail(`${reader.chunkIndexes.length} chunk indexes for ${chunks} chunks`);
  const stats = reader.statistics;
  if (!stats) fail("no Statistics record in the summary");
  if (stats.messageCount !== BigInt(streamed.length))
    fail(`statistics count ${stats.messageCount} messages, the stream holds ${streamed.length}`);
  if (stats.chunkCount !== chunks) fail(`statistics count ${stats.chunkCount} chunks, the index ${chunks}`);
  let i = 0;
  const sorted = [...streamed].sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  const seenIndexed = new Map();
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    seenIndexed.set(m.channelId, (seenIndexed.get(m.channelId) ?? 0) + 1);
    if (m.logTime !== sorted[i]?.logTime) fail(`indexed message ${i} is at ${m.logTime}, expected ${sorted[i]?.logTime}`);
    ++i;
  }
  indexedCount = i;
  if (i !== streamed.length) fail(`the index reaches ${i} messages, the stream holds ${streamed.length}`);
  for (const [id, n] of seenIndexed)
    if (stats.channelMessageCounts.get(id) !== BigInt(n))
      fail(`channel ${id}: statistics say ${stats.channelMessageCounts.get(id)}, the index has ${n}`);
}

// 3. Every message decodes against its schema and re-encodes to the same bytes.
const plain = (v) =>
  typeof v === "bigint"
    ? v.toString()
    : ArrayBuffer.isView(v)
      ? Array.from(v, plain)
      : Array.isArray(v)
        ? v.map(plain)
        : v && typeof v === "object"
          ? Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]))
          : v;
const codecs = new Map();
const topics = {};
for (const m of streamed) {
  const ch = channels.get(m.channelId);
  if (!ch) fail(`message on unknown channel ${m.channelId}`);
  if (ch.messageEncoding !== "cdr") fail(`${ch.topic}: message encoding ${ch.messageEncoding}`);
  let codec = codecs.get(ch.schemaId);
  if (!codec) {
    const s = schemas.get(ch.schemaId);
    if (!s || s.encoding !== "omgidl") fail(`${ch.topic}: schema ${ch.schemaId} is not omgidl`);
    const defs = parseIDL(new TextDecoder().decode(s.data));
    codec = { name: s.name, reader: new MessageReader(s.name, defs), writer: new MessageWriter(s.name, defs) };
    codecs.set(ch.schemaId, codec);
  }
  const value = codec.reader.readMessage(m.data);
  const again = codec.writer.writeMessage(value);
  if (again.byteLength !== m.data.byteLength || again.some((b, k) => b !== m.data[k]))
    fail(`${ch.topic} message ${m.sequence}: re-encoded bytes differ from the recorded ones`);
  const t = (topics[ch.topic] ??= { count: 0, schema: codec.name, first: plain(value) });
  t.count += 1;
  t.last = plain(value);
  t.last_log_time = m.logTime.toString();
  t.first_log_time ??= m.logTime.toString();
}
console.log(JSON.stringify({ complete: footer, chunks, messages: streamed.length, indexed: indexedCount, topics }));
