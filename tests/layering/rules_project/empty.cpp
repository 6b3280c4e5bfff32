// A translation unit for the rule-checking project; it is configured, never built.
int layering_rules_empty() {
  return 0;
}
