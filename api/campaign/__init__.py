"""Campaigns: many (scenario, seed) runs on a process pool or a Ray cluster, truth beside outcome.

``tasks`` says what to run, ``task_run`` runs one task in a worker, ``fastener_facts`` puts each
fastener's world truth beside what the loop reported, ``results_store`` keeps them in SQL,
``runner`` drives the pool or Ray backends, ``summary`` and ``failure_causes`` aggregate, and
``report`` / ``report_page`` write the Markdown and the plotly page (docs/campaigns.md).
"""
